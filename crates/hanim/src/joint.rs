//! Joint identities and name lookup (canonical names, H-Anim 1.x aliases, case).

use crate::tables::{JOINTS, JOINT_COUNT};
use crate::JointInfo;
use diag::edit_distance;
use std::collections::HashMap;
use std::fmt;
use std::sync::OnceLock;

/// One of the H-Anim 2.0 joints: an index into [`crate::tables::JOINTS`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct JointId(u16);

/// Body side of a joint, from its `l_`/`r_` prefix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
    Centre,
}

/// A fast hash for short ASCII names (FNV-1a on eight bytes at a time): names come from
/// our own table and from the files being read, which can only make a lookup slower, not
/// wrong.  SipHash, the standard one, cost more than the rest of a lookup.
#[derive(Default)]
struct NameHasher(u64);

impl std::hash::Hasher for NameHasher {
    fn write(&mut self, bytes: &[u8]) {
        let mut h = self.0 ^ 0xcbf2_9ce4_8422_2325;
        let mut words = bytes.chunks_exact(8);
        for w in words.by_ref() {
            h = (h ^ u64::from_le_bytes(w.try_into().unwrap())).wrapping_mul(0x0000_0100_0000_01b3);
            h ^= h >> 29;
        }
        for &b in words.remainder() {
            h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
        self.0 = h ^ (h >> 32);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

type Names<K> = HashMap<K, u16, std::hash::BuildHasherDefault<NameHasher>>;

/// Exact names, and lower-cased names, to joint indices.
type NameMaps = (Names<&'static str>, Names<String>);

fn lookup() -> &'static NameMaps {
    static MAP: OnceLock<NameMaps> = OnceLock::new();
    MAP.get_or_init(|| {
        let mut exact = Names::default();
        let mut folded = Names::default();
        for (i, j) in JOINTS.iter().enumerate() {
            let i = i as u16;
            for name in std::iter::once(&j.name).chain(j.aliases.iter()) {
                // Canonical names win over aliases; an alias never displaces an earlier entry.
                exact.entry(*name).or_insert(i);
                folded.entry(name.to_ascii_lowercase()).or_insert(i);
            }
        }
        (exact, folded)
    })
}

impl JointId {
    /// The humanoid root (`humanoid_root`, H-Anim 1.x `HumanoidRoot`).
    pub const ROOT: JointId = JointId(0);

    /// Look a joint up by its H-Anim 2.0 name or any H-Anim 1.x / alias name.  Exact
    /// spellings are tried first, then a case-insensitive match (`humanoidRoot`).
    pub fn from_name(name: &str) -> Option<JointId> {
        let (exact, folded) = lookup();
        exact
            .get(name)
            .or_else(|| folded.get(&name.to_ascii_lowercase()))
            .map(|&i| JointId(i))
    }

    pub fn from_index(index: usize) -> Option<JointId> {
        (index < JOINT_COUNT).then_some(JointId(index as u16))
    }

    pub fn index(self) -> usize {
        self.0 as usize
    }

    pub fn info(self) -> &'static JointInfo {
        &JOINTS[self.0 as usize]
    }

    /// Canonical H-Anim 2.0 name.
    pub fn name(self) -> &'static str {
        self.info().name
    }

    pub fn parent(self) -> Option<JointId> {
        let p = self.info().parent;
        (p != u16::MAX).then_some(JointId(p))
    }

    pub fn loa(self) -> u8 {
        self.info().loa
    }

    pub fn side(self) -> Side {
        let n = self.name();
        if n.starts_with("l_") {
            Side::Left
        } else if n.starts_with("r_") {
            Side::Right
        } else {
            Side::Centre
        }
    }

    /// The same joint on the other side of the body (itself for central joints).
    pub fn mirror(self) -> JointId {
        let n = self.name();
        let other = match self.side() {
            Side::Left => format!("r_{}", &n[2..]),
            Side::Right => format!("l_{}", &n[2..]),
            Side::Centre => return self,
        };
        JointId::from_name(&other).unwrap_or(self)
    }

    /// All joints, parent before child.
    pub fn all() -> impl Iterator<Item = JointId> {
        (0..JOINT_COUNT as u16).map(JointId)
    }

    /// Up to `max` known names (canonical or alias) closest to `name` by edit distance,
    /// nearest first; for "did you mean" help.
    /// Costs at most a few microseconds whatever `name` is: names far longer than any
    /// joint name get no suggestion, and names whose length alone puts them out of reach
    /// are not compared.
    pub fn suggest(name: &str, max: usize) -> Vec<&'static str> {
        const LONGEST: usize = 64;
        let target_chars = name.chars().count();
        if target_chars > 2 * LONGEST {
            return Vec::new();
        }
        let target = name.to_ascii_lowercase();
        let limit = (target.len() / 2).max(3);
        let mut scored: Vec<(usize, &'static str)> = JOINTS
            .iter()
            .flat_map(|j| std::iter::once(j.name).chain(j.aliases.iter().copied()))
            .filter(|n| n.len().abs_diff(target_chars) <= limit)
            .map(|n| (edit_distance(&target, &n.to_ascii_lowercase()), n))
            .collect();
        scored.sort();
        let mut out: Vec<&'static str> = Vec::new();
        for (d, n) in scored {
            if d > limit || out.len() >= max {
                break;
            }
            if !out.contains(&n) {
                out.push(n);
            }
        }
        out
    }
}

impl fmt::Display for JointId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn name(n: &str) -> &'static str {
        JointId::from_name(n).unwrap().name()
    }

    #[test]
    fn aliases_resolve_to_canonical_names() {
        assert_eq!(name("HumanoidRoot"), "humanoid_root");
        assert_eq!(name("humanoidRoot"), "humanoid_root");
        assert_eq!(name("r_wrist"), "r_radiocarpal");
        assert_eq!(name("l_thumb1"), "l_carpometacarpal_1");
        assert_eq!(name("r_index1"), "r_metacarpophalangeal_2");
        assert_eq!(name("l_ankle"), "l_talocrural");
        assert_eq!(name("l_pinky3"), "l_carpal_distal_interphalangeal_5");
        assert_eq!(name("skullbase"), "skullbase");
        assert_eq!(name("l_metatarsal"), "l_tarsal_distal_interphalangeal_2");
        assert_eq!(name("r_metatarsal"), "r_tarsal_distal_interphalangeal_2");
        assert!(JointId::from_name("l_elbw").is_none());
    }

    #[test]
    fn suggestions_are_near() {
        let s = JointId::suggest("l_elbw", 3);
        assert_eq!(s[0], "l_elbow");
        let s = JointId::suggest("r_wirst", 3);
        assert!(s.contains(&"r_wrist"), "{s:?}");
        assert!(JointId::suggest("zzzzzzzzzzzzzzzzzzzzzzzzz", 3).is_empty());
        // Found by fuzzing: a 9 KB joint name took seconds per suggestion (issue 13).
        let t0 = std::time::Instant::now();
        for n in [1_000, 100_000, 10_000_000] {
            assert!(JointId::suggest(&"l_elbow".repeat(n / 7), 3).is_empty());
        }
        assert!(t0.elapsed().as_millis() < 500, "{:?}", t0.elapsed());
        assert_eq!(JointId::suggest("l_elbowx", 1), ["l_elbow"]);
    }

    #[test]
    fn mirror_and_side() {
        let l = JointId::from_name("l_shoulder").unwrap();
        assert_eq!(l.side(), Side::Left);
        assert_eq!(l.mirror().name(), "r_shoulder");
        assert_eq!(JointId::ROOT.mirror(), JointId::ROOT);
        assert_eq!(JointId::ROOT.parent(), None);
        assert_eq!(l.parent().unwrap().name(), "l_acromioclavicular");
    }
}
