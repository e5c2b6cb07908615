//! The policies' input rows, one layout for every stage: an env's row is its blocks side by
//! side, in a fixed order for each reader (`H` = history length, 69 = proprioception, 51 =
//! privileged; `ahc_env::obs`):
//!
//! | reader | row | width |
//! |---|---|---|
//! | teacher actor | history ++ proprioception ++ privileged | `H*69 + 69 + 51` |
//! | teacher critics | proprioception ++ privileged | `69 + 51` |
//! | student (distillation, fine-tuning, the robot) | history ++ proprioception | `H*69 + 69` |
//!
//! The history block is oldest first, its newest entry the current proprioception. Every
//! block is `[n, w_b]` row-major; the rows are `[n, sum of w_b]`.

/// Writes the rows of `n` envs from `blocks` (each `[n, w_b]`) into `out`, `[n, sum w_b]`.
/// Allocates nothing (it runs every policy step). Panics if a block's length is not a
/// multiple of `n` or `out` has another length.
pub fn write_rows_into(blocks: &[&[f32]], n: usize, out: &mut [f32]) {
    let width = |b: &[f32]| b.len() / n.max(1);
    for b in blocks {
        assert_eq!(
            b.len(),
            width(b) * n,
            "a block of {} values for {n} rows",
            b.len()
        );
    }
    let row_w = row_width(blocks, n);
    assert_eq!(out.len(), n * row_w, "rows [{n}, {row_w}]");
    for (i, row) in out.chunks_exact_mut(row_w.max(1)).enumerate().take(n) {
        let mut at = 0;
        for b in blocks {
            let w = width(b);
            row[at..at + w].copy_from_slice(&b[i * w..(i + 1) * w]);
            at += w;
        }
    }
}

/// [`write_rows_into`] a vector resized to fit (no allocation once it has the capacity).
pub fn write_rows(blocks: &[&[f32]], n: usize, out: &mut Vec<f32>) {
    out.resize(n * row_width(blocks, n), 0.0);
    write_rows_into(blocks, n, out);
}

/// The width of a row of `blocks` for `n` envs: the sum of the blocks' widths.
fn row_width(blocks: &[&[f32]], n: usize) -> usize {
    blocks.iter().map(|b| b.len() / n.max(1)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_the_blocks_side_by_side_env_by_env() {
        let history = [1.0, 2.0, 3.0, 4.0]; // [2, 2]
        let obs = [5.0, 6.0]; // [2, 1]
        let privileged = [7.0, 8.0, 9.0, 10.0, 11.0, 12.0]; // [2, 3]
        let mut out = vec![0.0; 3];
        write_rows(&[&history, &obs, &privileged], 2, &mut out);
        assert_eq!(
            out,
            [
                1.0, 2.0, 5.0, 7.0, 8.0, 9.0, 3.0, 4.0, 6.0, 10.0, 11.0, 12.0
            ]
        );
        let mut one = [0.0; 3];
        write_rows_into(&[&history[..2], &obs[..1]], 1, &mut one);
        assert_eq!(one, [1.0, 2.0, 5.0]);
    }

    #[test]
    #[should_panic(expected = "rows [2, 3]")]
    fn a_slice_of_the_wrong_length_is_refused() {
        write_rows_into(&[&[1.0; 4], &[2.0; 2]], 2, &mut [0.0; 5]);
    }
}
