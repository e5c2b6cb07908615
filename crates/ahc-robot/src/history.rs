//! The teachers' 10-step observation history, one ring per env.
//!
//! # Shapes
//! `write` produces `[len, dim]` oldest first (t-len+1 .. t). On reset an env's ring is filled
//! with its first observation, so a fresh episode never sees the previous one's.

/// A ring of the last `len` observations of one env.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct History {
    len: usize,
    dim: usize,
    data: Vec<f32>,
    head: usize,
}

impl History {
    pub fn new(len: usize, dim: usize) -> Self {
        Self {
            len,
            dim,
            data: vec![0.0; len * dim],
            head: 0,
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Forgets everything: every slot becomes `obs`.
    pub fn reset(&mut self, obs: &[f32]) {
        for slot in self.data.chunks_exact_mut(self.dim) {
            slot.copy_from_slice(obs);
        }
        self.head = self.len - 1;
    }

    /// Appends `obs` as the newest entry.
    pub fn push(&mut self, obs: &[f32]) {
        self.head = (self.head + 1) % self.len;
        self.data[self.head * self.dim..(self.head + 1) * self.dim].copy_from_slice(obs);
    }

    /// Writes `[len, dim]`, oldest first.
    pub fn write(&self, out: &mut [f32]) {
        debug_assert_eq!(out.len(), self.len * self.dim);
        for k in 0..self.len {
            let slot = (self.head + 1 + k) % self.len;
            out[k * self.dim..(k + 1) * self.dim]
                .copy_from_slice(&self.data[slot * self.dim..(slot + 1) * self.dim]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oldest_first_and_reset_forgets() {
        let mut h = History::new(3, 2);
        h.reset(&[0.0, 0.0]);
        h.push(&[1.0, 1.0]);
        h.push(&[2.0, 2.0]);
        let mut out = [0.0; 6];
        h.write(&mut out);
        assert_eq!(out, [0.0, 0.0, 1.0, 1.0, 2.0, 2.0]);
        h.push(&[3.0, 3.0]);
        h.write(&mut out);
        assert_eq!(out, [1.0, 1.0, 2.0, 2.0, 3.0, 3.0]);
        h.reset(&[9.0, 8.0]);
        h.write(&mut out);
        assert_eq!(out, [9.0, 8.0, 9.0, 8.0, 9.0, 8.0]);
    }
}
