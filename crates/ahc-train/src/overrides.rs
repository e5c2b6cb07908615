//! `--set KEY=VALUE` overrides of a run's config, and the list of every key they accept
//! (`ahc train --list-keys`): key, type, default and the first line of its doc, generated from
//! the config structs themselves (their serde layout and doc comments, through `schemars`), so
//! the list cannot drift from what `--set` and `config.toml` read.

use crate::error::{Result, TrainError};
use schemars::JsonSchema;
use serde::Serialize;
use serde_json::{Map, Value};

/// Applies `key=value` overrides (dotted keys, TOML values: `ppo.learning_rate=3e-4`,
/// `env.walk.scales.collision=0`, `num_envs=128`) to a config; errors name the key.
pub fn apply_overrides<C>(cfg: &C, sets: &[String]) -> Result<C>
where
    C: Serialize + serde::de::DeserializeOwned,
{
    let mut value = toml::Value::try_from(cfg)
        .map_err(|e| TrainError::Shape(format!("the config as TOML: {e}")))?;
    for s in sets {
        let (key, raw) = s
            .split_once('=')
            .ok_or_else(|| override_error(s, "expected key=value"))?;
        // A TOML value (number, bool, array, quoted string), else the raw text as a string.
        let parsed = toml::from_str::<toml::Table>(&format!("v = {raw}"))
            .ok()
            .and_then(|t| t.get("v").cloned())
            .unwrap_or_else(|| toml::Value::String(raw.to_string()));
        let mut node = &mut value;
        let parts: Vec<&str> = key.split('.').collect();
        for (i, p) in parts.iter().enumerate() {
            let table = node
                .as_table_mut()
                .ok_or_else(|| override_error(s, format!("'{p}' is not inside a table")))?;
            if i + 1 == parts.len() {
                table.insert(p.to_string(), parsed.clone());
                break;
            }
            node = table
                .entry(p.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        }
    }
    value
        .try_into()
        .map_err(|e: toml::de::Error| override_error(&sets.join(" "), e))
}

fn override_error(set: &str, reason: impl std::fmt::Display) -> TrainError {
    TrainError::Override {
        set: set.to_string(),
        reason: reason.to_string(),
    }
}

/// One settable key of a config.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyDoc {
    /// Dotted key as `--set` takes it (`ppo.learning_rate`).
    pub key: String,
    /// `float`, `integer`, `bool`, `string`, `one of "a" | "b"`, `[float; 2]`, ...
    pub kind: String,
    /// The value in `cfg`, in TOML (`unset` for an absent optional value).
    pub default: String,
    /// First line of the field's doc comment (its type's where the field has none).
    pub doc: String,
}

/// Every leaf key of `cfg`'s type with its value in `cfg`: tables are walked into, maps
/// (reward scales, group weights) list the entries `cfg` holds, optional tables that `cfg`
/// leaves unset list their fields as `unset`.
pub fn list_keys<C: JsonSchema + Serialize>(cfg: &C) -> Result<Vec<KeyDoc>> {
    let schema = schemars::schema_for!(C).to_value();
    let no_defs = Map::new();
    let defs = schema
        .get("$defs")
        .and_then(Value::as_object)
        .unwrap_or(&no_defs);
    let value = serde_json::to_value(cfg)
        .map_err(|e| TrainError::Shape(format!("the config as JSON: {e}")))?;
    let mut out = Vec::new();
    walk(defs, &schema, Some(&value), "", "", &mut out);
    Ok(out)
}

/// The schema behind `$ref`s and `Option`'s `anyOf [T, null]`, with whether null is allowed.
fn resolve<'a>(defs: &'a Map<String, Value>, mut node: &'a Value) -> (&'a Value, bool) {
    let mut optional = false;
    for _ in 0..8 {
        if let Some(r) = node.get("$ref").and_then(Value::as_str) {
            match r.rsplit('/').next().and_then(|n| defs.get(n)) {
                Some(d) => node = d,
                None => break,
            }
        } else if let Some(alts) = node.get("anyOf").and_then(Value::as_array) {
            let not_null: Vec<&Value> = alts
                .iter()
                .filter(|a| a.get("type").and_then(Value::as_str) != Some("null"))
                .collect();
            optional |= not_null.len() < alts.len();
            match not_null.as_slice() {
                [one] => node = one,
                _ => break,
            }
        } else {
            break;
        }
    }
    if node
        .get("type")
        .and_then(Value::as_array)
        .is_some_and(|t| t.iter().any(|x| x.as_str() == Some("null")))
    {
        optional = true;
    }
    (node, optional)
}

/// The doc's first sentence on one line, without the markdown escapes of `schemars`.
fn first_line(doc: &str) -> String {
    let para = doc.split("\n\n").next().unwrap_or("");
    let line = para.split_whitespace().collect::<Vec<_>>().join(" ");
    let line = line.replace("\\[", "[").replace("\\]", "]");
    match line.find(". ") {
        Some(i) => line[..=i].to_string(),
        None => line,
    }
}

fn description(node: &Value) -> Option<&str> {
    node.get("description").and_then(Value::as_str)
}

fn walk(
    defs: &Map<String, Value>,
    node: &Value,
    value: Option<&Value>,
    key: &str,
    doc: &str,
    out: &mut Vec<KeyDoc>,
) {
    let (t, optional) = resolve(defs, node);
    let doc = if doc.is_empty() {
        description(node).or(description(t)).unwrap_or("")
    } else {
        doc
    };
    let value = value.filter(|v| !v.is_null());
    if let Some(props) = t.get("properties").and_then(Value::as_object) {
        for (name, sub) in props {
            let sub_key = if key.is_empty() {
                name.clone()
            } else {
                format!("{key}.{name}")
            };
            let sub_doc = description(sub).unwrap_or("");
            walk(
                defs,
                sub,
                value.and_then(|v| v.get(name)),
                &sub_key,
                sub_doc,
                out,
            );
        }
        return;
    }
    if let Some(items) = t.get("additionalProperties").filter(|a| a.is_object()) {
        // A map: one key per entry the config holds, or `KEY.<name>` for an empty one.
        match value.and_then(Value::as_object).filter(|m| !m.is_empty()) {
            Some(map) => {
                for (name, v) in map {
                    walk(defs, items, Some(v), &format!("{key}.{name}"), doc, out);
                }
            }
            None => walk(defs, items, None, &format!("{key}.<name>"), doc, out),
        }
        return;
    }
    let mut kind = kind_of(defs, t);
    if optional {
        kind.push_str(" (optional)");
    }
    // An f32 field (`format: float`) as f32 prints it: 0.99, not 0.9900000095367432.
    let single = t.get("format").and_then(Value::as_str) == Some("float");
    let default = match value {
        None => "unset".into(),
        Some(Value::Number(n)) if single => n.as_f64().map_or_else(
            || n.to_string(),
            |x| {
                let s = (x as f32).to_string();
                if s.contains(['.', 'e', 'n', 'i']) {
                    s
                } else {
                    format!("{s}.0")
                }
            },
        ),
        Some(v) => toml_text(v),
    };
    out.push(KeyDoc {
        key: key.to_string(),
        kind,
        default,
        doc: first_line(doc),
    });
}

/// A short name of a leaf schema's type.
fn kind_of(defs: &Map<String, Value>, t: &Value) -> String {
    // Each alternative of an enum: `"name"` for a unit variant, `{ name = ... }` for one
    // that carries data.
    let consts = |alts: &Vec<Value>| -> Option<Vec<String>> {
        alts.iter()
            .map(|a| {
                let (a, _) = resolve(defs, a);
                a.get("const")
                    .or_else(|| a.get("enum").and_then(|e| e.get(0)))
                    .map(|c| c.to_string())
                    .or_else(|| {
                        let props = a.get("properties")?.as_object()?;
                        (props.len() == 1)
                            .then(|| format!("{{ {} = ... }}", props.keys().next().expect("one")))
                    })
            })
            .collect()
    };
    if let Some(e) = t.get("enum").and_then(Value::as_array) {
        let names: Vec<String> = e.iter().map(Value::to_string).collect();
        return format!("one of {}", names.join(" | "));
    }
    if let Some(c) = t.get("const") {
        return format!("one of {c}");
    }
    for k in ["oneOf", "anyOf"] {
        if let Some(alts) = t.get(k).and_then(Value::as_array) {
            return match consts(alts) {
                Some(names) => format!("one of {}", names.join(" | ")),
                None => "table (see the docs)".into(),
            };
        }
    }
    let ty = match t.get("type") {
        Some(Value::String(s)) => s.as_str(),
        Some(Value::Array(a)) => a
            .iter()
            .filter_map(Value::as_str)
            .find(|s| *s != "null")
            .unwrap_or("null"),
        _ => "",
    };
    match ty {
        "number" => "float".into(),
        "integer" => "integer".into(),
        "boolean" => "bool".into(),
        "string" => "string".into(),
        "array" if t.get("prefixItems").is_some_and(Value::is_array) => {
            // A tuple: its items' kinds in order, `[integer, float]`.
            let items: Vec<String> = t["prefixItems"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|i| kind_of(defs, resolve(defs, i).0))
                .collect();
            format!("[{}]", items.join(", "))
        }
        "array" => {
            let item = t
                .get("items")
                .map(|i| kind_of(defs, resolve(defs, i).0))
                .unwrap_or_else(|| "value".into());
            match (
                t.get("minItems").and_then(Value::as_u64),
                t.get("maxItems").and_then(Value::as_u64),
            ) {
                (Some(a), Some(b)) if a == b => format!("[{item}; {a}]"),
                _ => format!("[{item}]"),
            }
        }
        "object" => "table".into(),
        _ => "value".into(),
    }
}

/// A JSON value as TOML writes it (`0.001`, `"plane"`, `[0.6, 1.0]`, `{ a = 1 }`).
fn toml_text(v: &Value) -> String {
    toml::Value::try_from(v).map_or_else(|_| v.to_string(), |t| t.to_string())
}

/// The keys as an aligned text table, one per line: key, type, default, doc.
pub fn keys_table(keys: &[KeyDoc]) -> String {
    let w = |f: fn(&KeyDoc) -> usize| keys.iter().map(f).max().unwrap_or(0);
    let (wk, wt) = (w(|k| k.key.len()), w(|k| k.kind.len()).min(28));
    let wd = w(|k| k.default.len()).min(24);
    let mut s = String::new();
    for k in keys {
        s.push_str(&format!(
            "{:wk$}  {:wt$}  {:wd$}  {}\n",
            k.key, k.kind, k.default, k.doc
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::teacher_run::{Preset, TrainConfig};
    use ahc_env::TaskKind;

    #[test]
    fn every_key_is_listed_with_its_default_and_doc_and_each_one_is_settable() {
        let cfg = TrainConfig::preset(TaskKind::Recover, Preset::Cpu);
        let keys = list_keys(&cfg).unwrap();
        let get = |k: &str| {
            keys.iter()
                .find(|d| d.key == k)
                .unwrap_or_else(|| panic!("{k} not listed"))
        };
        let lr = get("ppo.learning_rate");
        assert_eq!(lr.kind, "float");
        assert_eq!(
            lr.default,
            toml_text(&serde_json::json!(cfg.ppo.learning_rate))
        );
        assert!(!lr.doc.is_empty(), "{lr:?}");
        assert_eq!(get("num_envs").kind, "integer");
        assert_eq!(get("env.recover.force_curriculum.enabled").kind, "bool");
        assert!(
            get("env.task").kind.starts_with("one of"),
            "{:?}",
            get("env.task")
        );
        // f32 values as f32 prints them; enums with data name their variants.
        assert_eq!(get("ppo.gamma").default, "0.99");
        let act = &get("net.activation").kind;
        assert!(
            act.contains("\"elu\"") && act.contains("{ leaky_relu = ... }"),
            "{act}"
        );
        // An optional table left unset lists its fields.
        let h = get("env.recover.force_curriculum.harness.tilt_stiffness");
        assert_eq!(h.default, "unset");
        assert!(h.doc.contains("N m"), "{h:?}");
        // Maps: the entries a config holds one by one, an empty one as KEY.<name>.
        assert_eq!(get("env.recover.group_weights.task").kind, "float");
        // (The recover preset sets one scale: listed by name, the walk scales empty.)
        assert_eq!(get("env.recover.scales.style_ang_vel_xy").default, "1.0");
        assert!(get("env.walk.scales.<name>").doc.contains("term name"));
        // No key twice; and --set takes every listed key with its own default back.
        let mut names: Vec<&str> = keys.iter().map(|k| k.key.as_str()).collect();
        names.sort_unstable();
        let n = names.len();
        names.dedup();
        assert_eq!(names.len(), n, "a key listed twice");
        assert!(n > 150, "only {n} keys");
        for k in keys.iter().filter(|k| k.default != "unset") {
            let set = format!("{}={}", k.key, k.default);
            let back: TrainConfig = apply_overrides(&cfg, &[set.clone()])
                .unwrap_or_else(|e| panic!("--set {set}: {e}"));
            assert_eq!(back, cfg, "--set {set} changed the config");
        }
    }

    #[test]
    fn an_override_of_an_unknown_key_is_an_error_naming_it() {
        let cfg = TrainConfig::preset(TaskKind::Walk, Preset::Cpu);
        let err = apply_overrides(&cfg, &["ppo.learning_rat=1e-3".into()]).unwrap_err();
        assert!(matches!(err, TrainError::Override { .. }), "{err:?}");
        assert!(err.to_string().contains("learning_rat"), "{err}");
    }
}
