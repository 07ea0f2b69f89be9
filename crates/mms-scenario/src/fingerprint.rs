//! [`Scenario::fingerprint`]: a digest of everything in a scenario that determines its runs,
//! so that results computed elsewhere (a sweep's chunks on the workers of a cluster) can be
//! checked to be of this scenario before they are merged.

use crate::arm::ArmSpec;
use crate::spec::{Scenario, Team};
use serde_json::Value;

/// FNV-1a, 128 bits: stable across processes, machines and builds (unlike `std`'s hashers).
/// It catches mistakes (chunks of another scenario), not forgeries.
#[derive(Debug)]
pub(crate) struct Fnv128(u128);

impl Fnv128 {
    const OFFSET: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;

    pub(crate) fn new() -> Fnv128 {
        Fnv128(Self::OFFSET)
    }

    pub(crate) fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u128::from(b)).wrapping_mul(Self::PRIME);
        }
    }

    pub(crate) fn finish(&self) -> u128 {
        self.0
    }
}

impl std::io::Write for Fnv128 {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.bytes(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl core::fmt::Write for Fnv128 {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        self.bytes(s.as_bytes());
        Ok(())
    }
}

impl Scenario {
    /// A digest of the scenario's canonical JSON ([`Scenario::to_value`]) in which each
    /// `urdf` arm's file path is replaced by a digest of the chain read from that file: two
    /// scenarios have the same fingerprint when every value that determines their runs is
    /// the same, whatever folder their URDF files were read from (a copy on another machine
    /// of a cluster). Stable across processes, machines and builds of the same format; a
    /// 128-bit FNV-1a, which tells scenarios apart but is no protection against forgery.
    pub fn fingerprint(&self) -> u128 {
        let mut value = self.to_value();
        let arms: Vec<&ArmSpec> = match &self.agents.team {
            Team::Same(arm) => vec![arm],
            Team::PerAgent(arms) => arms.iter().collect(),
        };
        let agents = &mut value["agents"];
        let slots: Vec<&mut Value> = if agents.get("arm").is_some() {
            agents.get_mut("arm").into_iter().collect()
        } else if let Some(Value::Array(items)) = agents.get_mut("arms") {
            items.iter_mut().collect()
        } else {
            Vec::new()
        };
        for (slot, arm) in slots.into_iter().zip(arms) {
            if let (ArmSpec::Urdf { chain, .. }, Some(path)) = (arm, slot.get_mut("path")) {
                let mut h = Fnv128::new();
                // Debug of plain data (f64s in their shortest round-trip form): deterministic.
                let _ = core::fmt::Write::write_fmt(&mut h, format_args!("{:?}", chain.0));
                *path = Value::String(format!("urdf chain {:032x}", h.finish()));
            }
        }
        let mut h = Fnv128::new();
        // Writing into the hasher cannot fail.
        let _ = serde_json::to_writer(&mut h, &value);
        h.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv128_of_known_inputs() {
        // The reference values of FNV-1a 128.
        let of = |s: &str| {
            let mut h = Fnv128::new();
            h.bytes(s.as_bytes());
            h.finish()
        };
        assert_eq!(of(""), 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d);
        assert_eq!(of("a"), 0xd228_cb69_6f1a_8caf_7891_2b70_4e4a_8964);
    }
}
