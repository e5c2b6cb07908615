//! Named values over an [`Exchange`]: a `name -> f64` map from every rank gathered at rank 0
//! (the fine-tuning workers' metrics rows), and one value from rank 0 to every rank.
//!
//! A map travels as one `f64` vector: `[entries, (name length, name bytes.., value)..]`,
//! padded to the longest rank's length (the collectives need equal lengths), so NaN values
//! arrive as NaN and names as they were sent.

use std::collections::BTreeMap;

use crate::error::{ExchangeError, Op};
use crate::exchange::Exchange;

/// Every rank's map, at rank 0 in rank order (its own first); `None` on the other ranks.
pub fn gather_named(
    ex: &mut dyn Exchange,
    map: &BTreeMap<String, f64>,
) -> Result<Option<Vec<BTreeMap<String, f64>>>, ExchangeError> {
    let mut local = vec![map.len() as f64];
    for (name, v) in map {
        local.push(name.len() as f64);
        local.extend(name.bytes().map(f64::from));
        local.push(*v);
    }
    let mut lens = vec![0.0f64; ex.size()];
    lens[ex.rank()] = local.len() as f64;
    ex.all_reduce_sum(&mut lens)?;
    let longest = lens.iter().fold(0.0f64, |a, b| a.max(*b)) as usize;
    local.resize(longest, 0.0);
    let Some(all) = ex.gather_f64(&local)? else {
        return Ok(None);
    };
    all.iter()
        .map(|v| decode(v))
        .collect::<Result<_, _>>()
        .map(Some)
}

fn decode(v: &[f64]) -> Result<BTreeMap<String, f64>, ExchangeError> {
    let broken = |detail: &str| ExchangeError::Invariant {
        op: Op::Gather,
        detail: format!("a gathered name -> value map: {detail}"),
    };
    let mut at = 1;
    let mut map = BTreeMap::new();
    let entries = *v.first().ok_or_else(|| broken("empty"))? as usize;
    for _ in 0..entries {
        let len = *v.get(at).ok_or_else(|| broken("cut short"))? as usize;
        let bytes = v
            .get(at + 1..at + 1 + len)
            .ok_or_else(|| broken("cut short"))?;
        let name = String::from_utf8(bytes.iter().map(|b| *b as u8).collect())
            .map_err(|_| broken("a name is not UTF-8"))?;
        let value = *v.get(at + 1 + len).ok_or_else(|| broken("cut short"))?;
        map.insert(name, value);
        at += len + 2;
    }
    Ok(map)
}

/// Rank 0's `v` on every rank.
pub fn share_from_root(ex: &mut dyn Exchange, v: f64) -> Result<f64, ExchangeError> {
    let mut b = [if ex.rank() == 0 { v } else { 0.0 }];
    ex.all_reduce_sum(&mut b)?;
    Ok(b[0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ThreadGroup;

    #[test]
    fn maps_of_different_sizes_arrive_whole_at_rank_0() {
        let mut eps = ThreadGroup::new(2).into_iter();
        let (mut e0, mut e1) = (eps.next().unwrap(), eps.next().unwrap());
        let walk = BTreeMap::from([
            ("walk/reward/walk".to_string(), 0.25),
            ("walk/episode/length".to_string(), f64::NAN),
        ]);
        let recover = BTreeMap::from([("recover/kl ü".to_string(), -3.5)]);
        let r2 = recover.clone();
        let h = std::thread::spawn(move || {
            let got = gather_named(&mut e1, &r2).unwrap();
            (got, share_from_root(&mut e1, 7.0).unwrap())
        });
        let all = gather_named(&mut e0, &walk).unwrap().unwrap();
        assert_eq!(share_from_root(&mut e0, 42.0).unwrap(), 42.0);
        let (other, shared) = h.join().unwrap();
        assert!(other.is_none());
        assert_eq!(shared, 42.0);
        assert_eq!(all.len(), 2);
        assert_eq!(all[0]["walk/reward/walk"], 0.25);
        assert!(all[0]["walk/episode/length"].is_nan());
        assert_eq!(all[0].len(), 2);
        assert_eq!(all[1], recover);
    }

    #[test]
    fn a_cut_vector_is_an_error_not_a_short_map() {
        assert!(decode(&[2.0, 1.0, 120.0, 1.0]).is_err());
        assert_eq!(decode(&[0.0, 9.0, 9.0]).unwrap(), BTreeMap::new());
    }
}
