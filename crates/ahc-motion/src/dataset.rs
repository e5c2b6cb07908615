//! [`MotionDataset`]: the reference clips of one behavior at the policy rate, and uniform
//! sampling of joint windows for the AMP discriminator.
//!
//! A sample of `n` windows of `len` frames is a flat `f32` vector of shape `[n, len * 20]`
//! (row-major; each row frame-major as in [`crate::clip`]). Every valid window start of every
//! clip is equally likely, so a clip contributes in proportion to its length. The same
//! generator state gives the same sample.

use ahc_sim::robot::NUM_JOINTS;
use rand::Rng;

use crate::clip::MotionClip;
use crate::error::MotionError;

/// The paper's policy rate [Hz]: reference windows are sampled at this rate.
pub const POLICY_HZ: f64 = 50.0;
/// Frames per AMP window: `(t-3, t-2, t-1, t, t+1)`.
pub const AMP_WINDOW: usize = 5;

/// Clips of one behavior resampled to a common rate.
#[derive(Clone, Debug)]
pub struct MotionDataset {
    clips: Vec<MotionClip>,
    fps: f64,
}

impl MotionDataset {
    /// Validates every clip and resamples those not at `fps` [Hz].
    pub fn new(clips: Vec<MotionClip>, fps: f64) -> Result<Self, MotionError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(MotionError::Argument(format!(
                "data set rate must be finite and positive, got {fps}"
            )));
        }
        if clips.is_empty() {
            return Err(MotionError::Argument(
                "a data set needs at least one clip".into(),
            ));
        }
        let mut out = Vec::with_capacity(clips.len());
        for clip in clips {
            clip.validate()?;
            out.push(if (clip.fps - fps).abs() < 1e-9 {
                clip
            } else {
                clip.resample(fps)
            });
        }
        Ok(Self { clips: out, fps })
    }

    /// [`MotionDataset::new`] at [`POLICY_HZ`].
    pub fn at_policy_rate(clips: Vec<MotionClip>) -> Result<Self, MotionError> {
        Self::new(clips, POLICY_HZ)
    }

    /// The clips, at [`MotionDataset::fps`].
    pub fn clips(&self) -> &[MotionClip] {
        &self.clips
    }

    /// Frame rate [Hz] of every clip.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// Number of valid window starts of `len` frames over all clips.
    pub fn num_windows(&self, len: usize) -> usize {
        self.clips.iter().map(|c| c.num_windows(len)).sum()
    }

    /// `(clip, start frame)` of window number `index` (clips in order, starts in order).
    pub fn locate(&self, index: usize, len: usize) -> Option<(usize, usize)> {
        let mut rest = index;
        for (c, clip) in self.clips.iter().enumerate() {
            let n = clip.num_windows(len);
            if rest < n {
                return Some((c, rest));
            }
            rest -= n;
        }
        None
    }

    /// `n` window starts `(clip, start frame)` drawn uniformly over all valid starts.
    pub fn sample_starts<R: Rng + ?Sized>(
        &self,
        n: usize,
        len: usize,
        rng: &mut R,
    ) -> Result<Vec<(usize, usize)>, MotionError> {
        let counts: Vec<usize> = self.clips.iter().map(|c| c.num_windows(len)).collect();
        let total: usize = counts.iter().sum();
        if total == 0 {
            return Err(MotionError::NoWindows {
                len,
                clips: self.clips.len(),
                longest: self.clips.iter().map(MotionClip::len).max().unwrap_or(0),
            });
        }
        // ends[c] = number of starts in clips 0..=c.
        let ends: Vec<usize> = counts
            .iter()
            .scan(0, |acc, &k| {
                *acc += k;
                Some(*acc)
            })
            .collect();
        Ok((0..n)
            .map(|_| {
                let i = rng.random_range(0..total);
                let c = ends.partition_point(|&e| e <= i);
                let before = if c == 0 { 0 } else { ends[c - 1] };
                (c, i - before)
            })
            .collect())
    }

    /// `n` windows of `len` frames, shape `[n, len * 20]`, drawn uniformly over all valid
    /// starts of all clips. Errors when no clip has `len` frames.
    pub fn sample_windows<R: Rng + ?Sized>(
        &self,
        n: usize,
        len: usize,
        rng: &mut R,
    ) -> Result<Vec<f32>, MotionError> {
        let starts = self.sample_starts(n, len, rng)?;
        let mut out = Vec::with_capacity(n * len * NUM_JOINTS);
        for (c, s) in starts {
            let fits = self.clips[c].extend_window(s, len, &mut out);
            debug_assert!(fits, "sampled start {s} of clip {c} must fit");
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quat;

    fn clip(name: &str, frames: usize, base: f64) -> MotionClip {
        MotionClip {
            name: name.into(),
            fps: POLICY_HZ,
            root_pos: vec![[0.0, 0.0, 0.7]; frames],
            root_quat_xyzw: vec![quat::IDENTITY; frames],
            joints: (0..frames)
                .map(|f| [base + 0.001 * f as f64; NUM_JOINTS])
                .collect(),
        }
    }

    #[test]
    fn locate_walks_the_clips_in_order() {
        let d = MotionDataset::at_policy_rate(vec![clip("a", 7, 0.0), clip("b", 10, 0.1)]).unwrap();
        assert_eq!(d.num_windows(5), 3 + 6);
        assert_eq!(d.locate(0, 5), Some((0, 0)));
        assert_eq!(d.locate(2, 5), Some((0, 2)));
        assert_eq!(d.locate(3, 5), Some((1, 0)));
        assert_eq!(d.locate(8, 5), Some((1, 5)));
        assert_eq!(d.locate(9, 5), None);
    }

    #[test]
    fn no_window_fits_is_an_error() {
        let d = MotionDataset::at_policy_rate(vec![clip("a", 3, 0.0)]).unwrap();
        let mut rng = <rand_pcg::Pcg64Mcg as rand::SeedableRng>::seed_from_u64(1);
        let e = d.sample_windows(4, 5, &mut rng).unwrap_err().to_string();
        assert!(e.contains("longest of the 1 clips has 3 frames"), "{e}");
    }
}
