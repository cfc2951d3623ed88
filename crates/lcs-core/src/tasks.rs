//! Task generators for tests, benches and examples.

use rand::RngExt;

use crate::condition::low_mask;
use crate::rng;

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
