//! Config defaults, serde names and validation errors that name the field.

use ahc_terrain::{
    DiscreteParams, EvalTask, EvalTerrainConfig, HurdleParams, SlopeParams, TerrainError,
    TerrainGridConfig, TerrainKind, build_eval, build_grid,
};

fn grid_field(cfg: &TerrainGridConfig) -> String {
    cfg.validate().unwrap_err().field().unwrap().to_string()
}

fn eval_field(cfg: &EvalTerrainConfig) -> String {
    cfg.validate().unwrap_err().field().unwrap().to_string()
}

#[test]
fn defaults_are_the_paper_values() {
    let g = TerrainGridConfig::default();
    assert_eq!(g.levels, 10);
    assert_eq!(g.columns.len(), 12);
    for (c, k) in g.columns.iter().enumerate() {
        assert_eq!(*k, TerrainKind::ALL[c / 3]);
    }
    assert_eq!((g.patch_size, g.cell, g.border), (8.0, 0.1, 8.0));
    assert_eq!(g.slope.max_slope_deg, 16.6);
    assert_eq!(g.hurdle.max_height, 0.10);
    let d = &g.discrete;
    assert_eq!(
        (d.count, d.min_side, d.max_side, d.min_height, d.max_height),
        (20, 0.5, 2.0, 0.03, 0.15)
    );
    g.validate().unwrap();
    let e = EvalTerrainConfig::default();
    assert_eq!((e.slope_min_deg, e.slope_max_deg), (12.0, 16.0));
    assert_eq!((e.hurdle_min_height, e.hurdle_max_height), (0.08, 0.10));
    assert_eq!((e.hurdles_locomotion, e.hurdles_recovery), (3, 8));
    assert_eq!(
        (
            e.discrete_min_height,
            e.discrete_max_height,
            e.discrete_count
        ),
        (0.08, 0.10, 20)
    );
    e.validate().unwrap();
}

#[test]
fn serde_uses_lowercase_kinds_defaults_and_rejects_unknown_fields() {
    let cfg: TerrainGridConfig = serde_json::from_str(
        r#"{"levels": 3, "columns": ["flat", "discrete"], "slope": {"max_slope_deg": 10.0}}"#,
    )
    .unwrap();
    assert_eq!(cfg.levels, 3);
    assert_eq!(cfg.columns, vec![TerrainKind::Flat, TerrainKind::Discrete]);
    assert_eq!(cfg.slope.max_slope_deg, 10.0);
    assert_eq!(cfg.slope.platform_size, 2.0);
    assert_eq!(cfg.patch_size, 8.0);
    let back: TerrainGridConfig =
        serde_json::from_str(&serde_json::to_string(&cfg).unwrap()).unwrap();
    assert_eq!(back, cfg);
    assert!(serde_json::from_str::<TerrainGridConfig>(r#"{"level": 3}"#).is_err());
    assert!(serde_json::from_str::<HurdleParams>(r#"{"hight": 0.1}"#).is_err());
    assert!(serde_json::from_str::<TerrainGridConfig>(r#"{"columns": ["stairs"]}"#).is_err());
    let task: EvalTask = serde_json::from_str(r#""recovery""#).unwrap();
    assert_eq!(task, EvalTask::Recovery);
    let e: EvalTerrainConfig = serde_json::from_str(r#"{"gap": 0.0}"#).unwrap();
    assert_eq!((e.gap, e.patch_size), (0.0, 8.0));
}

#[test]
fn grid_errors_name_the_field() {
    let base = TerrainGridConfig::default;
    assert_eq!(
        grid_field(&TerrainGridConfig {
            levels: 0,
            ..base()
        }),
        "levels"
    );
    assert_eq!(
        grid_field(&TerrainGridConfig {
            columns: vec![],
            ..base()
        }),
        "columns"
    );
    assert_eq!(
        grid_field(&TerrainGridConfig {
            cell: 0.0,
            ..base()
        }),
        "cell"
    );
    assert_eq!(
        grid_field(&TerrainGridConfig {
            patch_size: 8.05,
            ..base()
        }),
        "patch_size"
    );
    assert_eq!(
        grid_field(&TerrainGridConfig {
            border: -1.0,
            ..base()
        }),
        "border"
    );
    assert_eq!(
        grid_field(&TerrainGridConfig {
            levels: 100_000,
            ..base()
        }),
        "levels"
    );
    let slope = SlopeParams {
        max_slope_deg: -1.0,
        ..SlopeParams::default()
    };
    assert_eq!(
        grid_field(&TerrainGridConfig { slope, ..base() }),
        "slope.max_slope_deg"
    );
    let slope = SlopeParams {
        platform_size: 9.0,
        ..SlopeParams::default()
    };
    assert_eq!(
        grid_field(&TerrainGridConfig { slope, ..base() }),
        "slope.platform_size"
    );
    let hurdle = HurdleParams {
        min_height: 0.2,
        ..HurdleParams::default()
    };
    assert_eq!(
        grid_field(&TerrainGridConfig { hurdle, ..base() }),
        "hurdle.max_height"
    );
    let hurdle = HurdleParams {
        spacing: [1.0, 0.1, 1.0],
        ..HurdleParams::default()
    };
    assert_eq!(
        grid_field(&TerrainGridConfig { hurdle, ..base() }),
        "hurdle.spacing[1]"
    );
    let hurdle = HurdleParams {
        thickness: 0.05,
        ..HurdleParams::default()
    };
    assert_eq!(
        grid_field(&TerrainGridConfig { hurdle, ..base() }),
        "hurdle.thickness"
    );
    let discrete = DiscreteParams {
        max_side: 3.5,
        ..DiscreteParams::default()
    };
    assert_eq!(
        grid_field(&TerrainGridConfig { discrete, ..base() }),
        "discrete.max_side"
    );
    let discrete = DiscreteParams {
        min_height: 0.0,
        ..DiscreteParams::default()
    };
    assert_eq!(
        grid_field(&TerrainGridConfig { discrete, ..base() }),
        "discrete.min_height"
    );
    assert_eq!(
        grid_field(&TerrainGridConfig {
            origin_square: 3.0,
            ..base()
        }),
        "origin_square"
    );
}

#[test]
fn eval_errors_name_the_field() {
    let base = EvalTerrainConfig::default;
    assert_eq!(
        eval_field(&EvalTerrainConfig {
            slope_max_deg: 10.0,
            ..base()
        }),
        "slope_max_deg"
    );
    assert_eq!(
        eval_field(&EvalTerrainConfig {
            hurdles_recovery: 0,
            ..base()
        }),
        "hurdles_recovery"
    );
    assert_eq!(
        eval_field(&EvalTerrainConfig {
            hurdles_locomotion: 60,
            ..base()
        }),
        "hurdles_locomotion"
    );
    assert_eq!(
        eval_field(&EvalTerrainConfig {
            discrete_max_height: 0.05,
            ..base()
        }),
        "discrete_max_height"
    );
    assert_eq!(
        eval_field(&EvalTerrainConfig {
            gap: 0.55,
            ..base()
        }),
        "gap"
    );
    assert_eq!(
        eval_field(&EvalTerrainConfig {
            start_offset: 9.0,
            ..base()
        }),
        "start_offset"
    );
}

#[test]
fn builders_return_the_error_with_field_and_value_in_the_message() {
    let bad = TerrainGridConfig {
        cell: -0.1,
        ..TerrainGridConfig::default()
    };
    let err = build_grid(&bad, 0).unwrap_err();
    assert!(matches!(err, TerrainError::InvalidConfig { .. }));
    let msg = err.to_string();
    assert!(msg.contains("`cell`") && msg.contains("-0.1"), "{msg}");
    let bad = EvalTerrainConfig {
        hurdle_min_height: 0.5,
        ..EvalTerrainConfig::default()
    };
    let msg = build_eval(&bad, EvalTask::Locomotion, 0)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("hurdle_max_height") && msg.contains("0.1"),
        "{msg}"
    );
}
