//! The thread group against hand-computed values, its errors, and that a departed peer
//! makes the others fail instead of hanging (every multi-thread test runs under a timeout).

use std::sync::mpsc;
use std::thread;
use std::time::Duration;

use ahc_exchange::{Exchange, ExchangeError, Op, ThreadExchange, ThreadGroup};

/// Runs `f` on another thread; panics if it does not finish within `secs` (a hang).
fn within<T: Send + 'static>(secs: u64, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(Duration::from_secs(secs)) {
        Ok(v) => v,
        Err(_) => panic!("timed out after {secs} s: a rank is hanging"),
    }
}

/// Runs `work(endpoint)` on one thread per rank; results in rank order.
fn on_each_rank<T: Send + 'static>(
    n: usize,
    work: impl Fn(ThreadExchange) -> T + Send + Sync + Copy + 'static,
) -> Vec<T> {
    within(20, move || {
        let handles: Vec<_> = ThreadGroup::new(n)
            .into_iter()
            .map(|ex| thread::spawn(move || work(ex)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("rank thread panicked"))
            .collect()
    })
}

type Received = (
    Option<Vec<Vec<f32>>>,
    Vec<f32>,
    Vec<f64>,
    Option<Vec<Vec<f64>>>,
);

#[test]
fn three_threads_gather_broadcast_and_sum_match_hand_values() {
    let results: Vec<Received> = on_each_rank(3, |mut ex| {
        let r = ex.rank() as f32;
        let gathered = ex.gather(&[r, r + 0.5]).unwrap();
        let mut params = if ex.rank() == 0 {
            vec![7.0, -1.0, 0.25]
        } else {
            vec![0.0; 3]
        };
        ex.broadcast(&mut params).unwrap();
        let mut sums = vec![ex.rank() as f64 + 1.0, 2f64.powi(ex.rank() as i32)];
        ex.all_reduce_sum(&mut sums).unwrap();
        let counts = ex.gather_f64(&[10.0 * ex.rank() as f64]).unwrap();
        ex.barrier().unwrap();
        (gathered, params, sums, counts)
    });
    assert_eq!(
        results[0].0,
        Some(vec![vec![0.0, 0.5], vec![1.0, 1.5], vec![2.0, 2.5]])
    );
    assert_eq!(results[0].3, Some(vec![vec![0.0], vec![10.0], vec![20.0]]));
    for (rank, (gathered, params, sums, counts)) in results.iter().enumerate() {
        if rank > 0 {
            assert_eq!(
                (gathered, counts),
                (&None, &None),
                "rank {rank} must get None"
            );
        }
        assert_eq!(params, &vec![7.0, -1.0, 0.25], "rank {rank} broadcast");
        assert_eq!(sums, &vec![6.0, 7.0], "rank {rank} sums: 1+2+3, 1+2+4");
    }
}

#[test]
fn endpoints_have_ranks_in_order_and_the_group_size() {
    let group = ThreadGroup::new(4);
    let ranks: Vec<(usize, usize)> = group.iter().map(|e| (e.rank(), e.size())).collect();
    assert_eq!(ranks, vec![(0, 4), (1, 4), (2, 4), (3, 4)]);
    assert!(ThreadGroup::new(0).is_empty());
}

#[test]
fn a_thousand_rounds_keep_every_result_in_its_round() {
    let totals: Vec<f64> = on_each_rank(3, |mut ex| {
        let mut total = 0.0;
        for round in 0..1000 {
            let mut buf = [round as f64 + ex.rank() as f64];
            ex.all_reduce_sum(&mut buf).unwrap();
            assert_eq!(buf[0], 3.0 * round as f64 + 3.0, "round {round}");
            let mut p = [if ex.rank() == 0 { round as f32 } else { -1.0 }];
            ex.broadcast(&mut p).unwrap();
            assert_eq!(p[0], round as f32, "broadcast round {round}");
            total += buf[0];
        }
        total
    });
    // sum over rounds of (3 round + 3) = 3 * 999 * 1000 / 2 + 3000
    assert_eq!(totals, vec![1_501_500.0; 3]);
}

#[test]
fn length_mismatch_is_an_error_on_every_rank_naming_both_lengths() {
    let errors: Vec<ExchangeError> = on_each_rank(3, |mut ex| {
        let len = if ex.rank() == 1 { 3 } else { 4 };
        ex.gather(&vec![1.0; len]).unwrap_err()
    });
    let want = ExchangeError::LengthMismatch {
        op: Op::Gather,
        lengths: vec![4, 3, 4],
    };
    assert_eq!(errors, vec![want.clone(), want.clone(), want]);
    let msg = errors[0].to_string();
    assert!(
        msg.contains("rank 0: 4") && msg.contains("rank 1: 3"),
        "{msg}"
    );
}

#[test]
fn broadcast_and_sum_length_mismatches_are_errors() {
    let errors: Vec<(ExchangeError, ExchangeError)> = on_each_rank(2, |mut ex| {
        let mut a = vec![0.0f32; 2 + ex.rank()];
        let b = ex.broadcast(&mut a).unwrap_err();
        let mut s = vec![0.0f64; 5 - ex.rank()];
        (b, ex.all_reduce_sum(&mut s).unwrap_err())
    });
    for (b, s) in errors {
        assert_eq!(
            b,
            ExchangeError::LengthMismatch {
                op: Op::Broadcast,
                lengths: vec![2, 3]
            }
        );
        assert_eq!(
            s,
            ExchangeError::LengthMismatch {
                op: Op::AllReduceSum,
                lengths: vec![5, 4]
            }
        );
    }
}

#[test]
fn different_operations_in_one_round_are_an_error() {
    let errors: Vec<ExchangeError> = on_each_rank(2, |mut ex| {
        if ex.rank() == 0 {
            ex.gather(&[1.0]).unwrap_err()
        } else {
            ex.barrier().unwrap_err()
        }
    });
    let want = ExchangeError::OpMismatch {
        ops: vec![Op::Gather, Op::Barrier],
    };
    assert_eq!(errors, vec![want.clone(), want]);
}

#[test]
fn a_dropped_endpoint_makes_waiting_ranks_fail_instead_of_hanging() {
    let errors = within(10, || {
        let mut group = ThreadGroup::new(3);
        let late = group.pop().expect("rank 2");
        let handles: Vec<_> = group
            .into_iter()
            .map(|mut ex| thread::spawn(move || ex.gather(&[1.0, 2.0]).unwrap_err()))
            .collect();
        thread::sleep(Duration::from_millis(50)); // let ranks 0 and 1 start waiting
        drop(late);
        handles
            .into_iter()
            .map(|h| h.join().unwrap())
            .collect::<Vec<_>>()
    });
    assert_eq!(
        errors,
        vec![
            ExchangeError::PeerGone {
                op: Op::Gather,
                rank: 0,
                peer: 2
            },
            ExchangeError::PeerGone {
                op: Op::Gather,
                rank: 1,
                peer: 2
            },
        ]
    );
}

#[test]
fn a_panicking_thread_makes_the_others_fail_on_their_next_call() {
    let results: Vec<Result<(), ExchangeError>> = within(10, || {
        let handles: Vec<_> = ThreadGroup::new(3)
            .into_iter()
            .map(|mut ex| {
                thread::spawn(move || {
                    ex.barrier().unwrap();
                    if ex.rank() == 1 {
                        panic!("rank 1 fails mid-training (expected by the test)");
                    }
                    ex.all_reduce_sum(&mut [1.0]).map(|_| ())
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or(Ok(())))
            .collect()
    });
    assert_eq!(
        results[0],
        Err(ExchangeError::PeerGone {
            op: Op::AllReduceSum,
            rank: 0,
            peer: 1
        })
    );
    assert_eq!(
        results[2],
        Err(ExchangeError::PeerGone {
            op: Op::AllReduceSum,
            rank: 2,
            peer: 1
        })
    );
}

#[test]
fn a_peer_leaving_after_the_last_round_does_not_spoil_that_round() {
    for _ in 0..200 {
        let gathered = within(10, || {
            let mut group = ThreadGroup::new(2);
            let mut other = group.pop().expect("rank 1");
            let mut main = group.pop().expect("rank 0");
            let h = thread::spawn(move || {
                other.gather(&[2.0]).unwrap();
                // `other` is dropped here, possibly before rank 0 has woken up.
            });
            let g = main.gather(&[1.0]);
            h.join().unwrap();
            g
        });
        assert_eq!(gathered, Ok(Some(vec![vec![1.0], vec![2.0]])));
    }
}
