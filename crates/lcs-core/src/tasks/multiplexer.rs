//! The Boolean multiplexer (Wilson 1995's single-step benchmark): `k` address bits select one
//! of `2^k` data bits, the correct output. 6, 11, 20 and 37 bits are k = 2, 3, 4, 5.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::{Environment, Outcome};
use crate::condition::low_mask;
use crate::rng::{self, Rng};

/// Correct output of the multiplexer with `address_bits` address lines for `message`: with the
/// SCS layout (`environ.scs`), the rightmost `address_bits` bits are the address (least
/// significant first) and the data bits follow to their left, so the output is integer bit
/// `address_bits + address`. E.g. the 6-multiplexer rule `###000:0`: address 0, data bit 2.
pub fn multiplexer_output(address_bits: u32, message: u64) -> u64 {
    let address = message & ((1u64 << address_bits) - 1);
    (message >> (u64::from(address_bits) + address)) & 1
}

/// `n` uniformly random multiplexer signals of `address_bits + 2^address_bits` bits and their
/// correct outputs. Panics if the signal does not fit one word (`address_bits` > 5).
pub fn multiplexer(address_bits: u32, n: usize, seed: u64) -> (Vec<u64>, Vec<u64>) {
    assert!(
        (1..=5).contains(&address_bits),
        "multiplexer: address_bits must be in 1..=5"
    );
    let len = address_bits as usize + (1usize << address_bits);
    let mut rng = rng::seeded(seed);
    let messages: Vec<u64> = (0..n)
        .map(|_| rng.random::<u64>() & low_mask(len))
        .collect();
    let outputs = messages
        .iter()
        .map(|&m| multiplexer_output(address_bits, m))
        .collect();
    (messages, outputs)
}

/// The multiplexer as an [`Environment`]: each problem is one uniformly random message; the
/// correct output earns `reward` (default 1), the other `punishment` (default 0).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Multiplexer {
    address_bits: u32,
    len: usize,
    message: [u64; 1],
    pub reward: f64,
    pub punishment: f64,
    rng: Rng,
}

impl Multiplexer {
    /// The multiplexer with `address_bits` in 1..=5 (3, 6, 11, 20, 37 bits), messages drawn
    /// from `seed`.
    pub fn new(address_bits: u32, seed: u64) -> Result<Self, crate::Error> {
        if !(1..=5).contains(&address_bits) {
            return Err(crate::Error::config(
                "address_bits",
                address_bits,
                "1..=5 (messages of at most 64 bits)",
            ));
        }
        Ok(Multiplexer {
            address_bits,
            len: address_bits as usize + (1usize << address_bits),
            message: [0],
            reward: 1.0,
            punishment: 0.0,
            rng: rng::seeded(seed),
        })
    }

    /// The multiplexer of `bits` = k + 2^k message bits (6, 11, 20, 37, ...).
    pub fn with_bits(bits: usize, seed: u64) -> Result<Self, crate::Error> {
        match (1..=5u32).find(|&k| k as usize + (1usize << k) == bits) {
            Some(k) => Self::new(k, seed),
            None => Err(crate::Error::config(
                "bits",
                bits,
                "k + 2^k for k in 1..=5 (3, 6, 11, 20, 37)",
            )),
        }
    }

    pub fn address_bits(&self) -> u32 {
        self.address_bits
    }
}

impl Environment for Multiplexer {
    fn message_len(&self) -> usize {
        self.len
    }
    fn action_len(&self) -> usize {
        1
    }
    fn max_reward(&self) -> f64 {
        self.reward.max(self.punishment)
    }
    fn reset(&mut self) {
        self.message[0] = self.rng.random::<u64>() & low_mask(self.len);
    }
    fn message(&self) -> &[u64] {
        &self.message
    }
    fn execute(&mut self, action: u64) -> Outcome {
        let correct = action == multiplexer_output(self.address_bits, self.message[0]);
        Outcome {
            reward: if correct {
                self.reward
            } else {
                self.punishment
            },
            terminal: true,
            correct: Some(correct),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn environment_rewards_the_selected_data_bit() {
        let mut env = Multiplexer::with_bits(11, 3).unwrap();
        assert_eq!((env.message_len(), env.address_bits()), (11, 3));
        for _ in 0..500 {
            env.reset();
            let m = env.message()[0];
            assert_eq!(m >> 11, 0);
            let out = multiplexer_output(3, m);
            let right = env.execute(out);
            assert_eq!(
                (right.reward, right.terminal, right.correct),
                (1.0, true, Some(true))
            );
            let wrong = env.execute(out ^ 1);
            assert_eq!((wrong.reward, wrong.correct), (0.0, Some(false)));
        }
        assert!(Multiplexer::with_bits(12, 0).is_err());
        assert!(
            Multiplexer::new(6, 0)
                .unwrap_err()
                .to_string()
                .contains("address_bits")
        );
    }
}
