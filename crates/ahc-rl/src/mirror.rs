//! Symmetry augmentation (Mittal et al. 2024; rsl_rl's `use_data_augmentation`): every
//! minibatch row is followed by its left-right mirror image, with the same advantage, returns
//! and old values, so one rollout teaches the policy and the critics both sides of each motion.
//!
//! # The mirrored row of sample `(o, c, a)`
//! `(M_o o, M_c c, M_a a)` with `M` the env's signed permutations ([`Mirror`]); its old
//! log-probability is the original's: `log pi_old(M_a a | M_o o)` equals it when the rollout
//! policy is itself symmetric (a mirror-symmetric mean and equal stds of partner joints), and
//! the clipped ratio bounds the error where it is not (rsl_rl's choice). The KL of an update
//! (`ppo.max_kl`, the adaptive rate) is measured on the original rows alone (`kl_weight` 0 on the
//! mirrored ones): the rollout's mean at a mirrored observation was never computed.
//!
//! # Shapes
//! An augmented minibatch has `2 M` rows, original `2 i`, mirror `2 i + 1` (interleaved, so each
//! update shard of contiguous rows holds both halves alike).

use crate::ppo::Minibatch;

/// One signed permutation: entry `i` of the image is `sign_i * row[source_i]`.
pub type Entries = Vec<(usize, f32)>;

/// The mirror maps of an environment's actor rows, critic rows and actions.
#[derive(Clone, Debug, PartialEq)]
pub struct Mirror {
    pub actor_obs: Entries,
    pub critic_obs: Entries,
    pub actions: Entries,
}

/// `m` is a signed permutation of `dim` entries that undoes itself; errors name the map.
fn check(name: &str, m: &Entries, dim: usize) -> Result<(), String> {
    if m.len() != dim {
        return Err(format!(
            "the {name} mirror has {} entries for rows of {dim}",
            m.len()
        ));
    }
    let mut seen = vec![false; dim];
    for (i, &(j, s)) in m.iter().enumerate() {
        if j >= dim || seen[j] || (s != 1.0 && s != -1.0) {
            return Err(format!(
                "the {name} mirror's entry {i} ({j}, {s}) is not a signed permutation"
            ));
        }
        seen[j] = true;
        let (back, s2) = m[j];
        if back != i || s * s2 != 1.0 {
            return Err(format!(
                "the {name} mirror is not its own inverse at entry {i}"
            ));
        }
    }
    Ok(())
}

impl Mirror {
    /// Errors unless each map fits its rows and is a signed permutation that undoes itself.
    pub fn validate(
        &self,
        actor_dim: usize,
        critic_dim: usize,
        action_dim: usize,
    ) -> Result<(), String> {
        check("actor observation", &self.actor_obs, actor_dim)?;
        check("critic observation", &self.critic_obs, critic_dim)?;
        check("action", &self.actions, action_dim)
    }

    /// `mb` with each row followed by its mirror image (`2 M` rows, see the module doc).
    pub fn augment(&self, mb: &Minibatch) -> Minibatch {
        let m = mb.advantages.len();
        let both = |d: &[f32], map: Option<&Entries>| {
            let w = d.len() / m.max(1);
            let mut out = Vec::with_capacity(2 * d.len());
            for row in d.chunks_exact(w.max(1)).take(m) {
                out.extend_from_slice(row);
                match map {
                    Some(map) => out.extend(map.iter().map(|&(j, s)| s * row[j])),
                    None => out.extend_from_slice(row),
                }
            }
            out
        };
        let kl_weight: Vec<f32> = (0..m)
            .flat_map(|i| [mb.kl_weight.get(i).copied().unwrap_or(1.0), 0.0])
            .collect();
        Minibatch {
            actor_obs: both(&mb.actor_obs, Some(&self.actor_obs)),
            critic_obs: both(&mb.critic_obs, Some(&self.critic_obs)),
            actions: both(&mb.actions, Some(&self.actions)),
            old_log_prob: both(&mb.old_log_prob, None),
            old_mean: both(&mb.old_mean, Some(&self.actions)),
            advantages: both(&mb.advantages, None),
            returns: both(&mb.returns, None),
            old_values: both(&mb.old_values, None),
            kl_weight,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn swap2() -> Entries {
        vec![(1, -1.0), (0, -1.0), (2, 1.0)]
    }

    #[test]
    fn rows_are_followed_by_their_images_and_only_originals_weigh_in_the_kl() {
        let mir = Mirror {
            actor_obs: swap2(),
            critic_obs: vec![(0, 1.0)],
            actions: vec![(1, 1.0), (0, 1.0)],
        };
        mir.validate(3, 1, 2).unwrap();
        let mb = Minibatch {
            actor_obs: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            critic_obs: vec![7.0, 8.0],
            actions: vec![0.1, 0.2, 0.3, 0.4],
            old_log_prob: vec![-1.0, -2.0],
            old_mean: vec![0.0, 1.0, 2.0, 3.0],
            advantages: vec![0.5, -0.5],
            returns: vec![1.0, 2.0],
            old_values: vec![3.0, 4.0],
            kl_weight: Vec::new(),
        };
        let a = mir.augment(&mb);
        assert_eq!(
            a.actor_obs,
            vec![
                1.0, 2.0, 3.0, -2.0, -1.0, 3.0, 4.0, 5.0, 6.0, -5.0, -4.0, 6.0
            ]
        );
        assert_eq!(a.critic_obs, vec![7.0, 7.0, 8.0, 8.0]);
        assert_eq!(a.actions, vec![0.1, 0.2, 0.2, 0.1, 0.3, 0.4, 0.4, 0.3]);
        assert_eq!(a.old_mean, vec![0.0, 1.0, 1.0, 0.0, 2.0, 3.0, 3.0, 2.0]);
        assert_eq!(a.old_log_prob, vec![-1.0, -1.0, -2.0, -2.0]);
        assert_eq!(a.advantages, vec![0.5, 0.5, -0.5, -0.5]);
        assert_eq!(a.kl_weight, vec![1.0, 0.0, 1.0, 0.0]);
        // A shard of the first two rows is one sample and its image.
        assert_eq!(a.rows(0..2).kl_weight, vec![1.0, 0.0]);
    }

    #[test]
    fn maps_that_are_not_mirrors_are_refused_by_name() {
        let ok = Mirror {
            actor_obs: swap2(),
            critic_obs: vec![(0, 1.0)],
            actions: vec![(0, 1.0)],
        };
        let e = ok.validate(4, 1, 1).unwrap_err();
        assert!(
            e.contains("actor observation") && e.contains("3 entries"),
            "{e}"
        );
        let mut twice = ok.clone();
        twice.actions = vec![(0, 1.0), (0, 1.0)];
        assert!(
            twice
                .validate(3, 1, 2)
                .unwrap_err()
                .contains("action mirror's entry 1")
        );
        let mut not_inverse = ok.clone();
        not_inverse.actor_obs = vec![(1, 1.0), (2, 1.0), (0, 1.0)];
        assert!(
            not_inverse
                .validate(3, 1, 1)
                .unwrap_err()
                .contains("own inverse")
        );
        let mut sign = ok;
        sign.actor_obs = vec![(1, 1.0), (0, -1.0), (2, 1.0)];
        assert!(sign.validate(3, 1, 1).unwrap_err().contains("own inverse"));
    }
}
