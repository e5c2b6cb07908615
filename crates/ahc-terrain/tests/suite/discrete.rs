//! Discrete blocks: count, sides, heights vs difficulty, placement constraints.

use ahc_terrain::DiscreteParams;
use ahc_terrain::generators::discrete;
use ahc_terrain::rng::stream;

use crate::common::{DIFFS, EPS, PATCH, SEEDS, central, max_abs_on_boundary, patch_field};

#[test]
fn twenty_blocks_within_paper_ranges_for_every_seed() {
    let p = DiscreteParams::default();
    let mut field = patch_field();
    let plat = central([0.0, 0.0, PATCH, PATCH], 2.0);
    let mut tallest = 0.0f32;
    for seed in SEEDS {
        for &d in &DIFFS {
            let mut rng = stream(seed, 5, 0, 0);
            let info = discrete::fill(&mut field, d, &mut rng, &p);
            let bound = 0.03 + d * (0.15 - 0.03);
            assert_eq!(info.obstacles.len(), 20, "seed {seed} d {d}");
            for b in &info.obstacles {
                for side in b.size() {
                    assert!((0.5 - 1e-5..=2.0 + 1e-5).contains(&side), "side {side}");
                }
                assert!(b.height >= 0.03 && b.height <= 0.15, "height {}", b.height);
                assert!(
                    b.height <= bound + 1e-6,
                    "height {} > bound {bound}",
                    b.height
                );
                let [x0, y0, x1, y1] = b.rect;
                assert!(x0 >= 0.1 - 1e-5 && y0 >= 0.1 - 1e-5);
                assert!(x1 <= PATCH - 0.1 + 1e-5 && y1 <= PATCH - 0.1 + 1e-5);
                // The block is drawn: its centre vertex is at least the block height.
                let h = field.height_at(0.5 * (x0 + x1), 0.5 * (y0 + y1));
                assert!(h >= b.height - 1e-6, "block not raised");
                tallest = tallest.max(b.height);
            }
            let (lo, hi) = field.min_max();
            assert_eq!(lo, 0.0);
            assert!(hi <= bound + 1e-6);
            assert!(field.max_in(plat).unwrap() < EPS, "platform covered");
            assert!(max_abs_on_boundary(&field, [0.0, 0.0, PATCH, PATCH]) < EPS);
        }
    }
    assert!(tallest > 0.14, "height range not used: tallest {tallest}");
}

#[test]
fn zero_difficulty_gives_minimum_height_blocks() {
    let p = DiscreteParams::default();
    let mut field = patch_field();
    let mut rng = stream(3, 5, 0, 0);
    let info = discrete::fill(&mut field, 0.0, &mut rng, &p);
    assert!(
        info.obstacles
            .iter()
            .all(|b| (b.height - 0.03).abs() < 1e-6)
    );
    assert!((field.min_max().1 - 0.03).abs() < 1e-6);
}

#[test]
fn vertex_heights_are_the_max_of_covering_blocks() {
    let p = DiscreteParams::default();
    let mut field = patch_field();
    let mut rng = stream(11, 5, 0, 0);
    let info = discrete::fill(&mut field, 1.0, &mut rng, &p);
    for iy in 0..field.ny {
        for ix in 0..field.nx {
            let [x, y] = field.vertex_pos(ix, iy);
            let want = info
                .obstacles
                .iter()
                .filter(|b| {
                    let r = b.rect;
                    x >= r[0] - 1e-4 && x <= r[2] + 1e-4 && y >= r[1] - 1e-4 && y <= r[3] + 1e-4
                })
                .fold(0.0f32, |m, b| m.max(b.height));
            assert!((field.vertex(ix, iy) - want).abs() < 1e-6, "({ix},{iy})");
        }
    }
}
