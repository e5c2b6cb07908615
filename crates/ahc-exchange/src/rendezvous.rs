//! The meeting point of a thread group: a mutex-protected round and a condition variable.
//!
//! Each round, every rank deposits its contribution; the last to arrive combines them,
//! stores the outcome, advances the round counter and wakes the others, who sleep on the
//! condition variable (no busy waiting). The outcome stays until the next round completes,
//! which cannot happen before every rank has taken its part (a rank deposits for round g+1
//! only after it has returned from round g).
//!
//! A rank whose endpoint is dropped (its thread returned, or unwound from a panic) marks the
//! group as left: ranks waiting in an incomplete round, and every later call, return
//! `ExchangeError::PeerGone` instead of waiting forever. A rank still alive but stuck in its
//! own work is not detected: the others wait for it.

use std::sync::{Condvar, Mutex, MutexGuard};

use crate::contribution::{Contribution, Outcome, Received, combine};
use crate::error::{ExchangeError, Op};

struct Round {
    /// Rounds completed so far.
    completed: u64,
    /// Contributions of the current round, by rank.
    slots: Vec<Option<Contribution>>,
    arrived: usize,
    /// Outcome of the last completed round.
    outcome: Option<Outcome>,
    /// The first rank that dropped its endpoint.
    gone: Option<usize>,
}

pub(crate) struct Rendezvous {
    size: usize,
    round: Mutex<Round>,
    done: Condvar,
}

impl Rendezvous {
    pub(crate) fn new(size: usize) -> Self {
        Rendezvous {
            size,
            round: Mutex::new(Round {
                completed: 0,
                slots: (0..size).map(|_| None).collect(),
                arrived: 0,
                outcome: None,
                gone: None,
            }),
            done: Condvar::new(),
        }
    }

    pub(crate) fn size(&self) -> usize {
        self.size
    }

    /// Hands in `rank`'s contribution for the current round and blocks until every rank has
    /// handed in (or a rank has left the group); returns this rank's part of the outcome.
    pub(crate) fn meet(
        &self,
        rank: usize,
        op: Op,
        contribution: Contribution,
    ) -> Result<Received, ExchangeError> {
        let poisoned = |_| ExchangeError::Poisoned { op, rank };
        let mut round = self.round.lock().map_err(poisoned)?;
        if let Some(peer) = round.gone {
            return Err(ExchangeError::PeerGone { op, rank, peer });
        }
        let this_round = round.completed;
        round.slots[rank] = Some(contribution);
        round.arrived += 1;
        if round.arrived == self.size {
            let contributions: Vec<Contribution> =
                round.slots.iter_mut().filter_map(Option::take).collect();
            round.outcome = Some(combine(contributions));
            round.arrived = 0;
            round.completed += 1;
            self.done.notify_all();
        } else {
            while round.completed == this_round {
                if let Some(peer) = round.gone {
                    return Err(ExchangeError::PeerGone { op, rank, peer });
                }
                round = self.done.wait(round).map_err(poisoned)?;
            }
        }
        match round.outcome.as_mut() {
            Some(outcome) => outcome.take_for(rank),
            None => Err(ExchangeError::Poisoned { op, rank }),
        }
    }

    /// Marks `rank` as gone and wakes every waiting rank.
    pub(crate) fn leave(&self, rank: usize) {
        let mut round = lock_even_if_poisoned(&self.round);
        round.gone.get_or_insert(rank);
        self.done.notify_all();
    }
}

fn lock_even_if_poisoned<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}
