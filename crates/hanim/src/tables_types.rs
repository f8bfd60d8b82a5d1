//! Row types of the generated H-Anim tables.

/// Where a default joint centre comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CentreSource {
    /// Given by the H-Anim 2.0 / X3DUOM 4.0 default-value table.
    Spec,
    /// The table gives none; derived by the rules in `docs/hanim.md`.
    Derived,
}

/// One H-Anim 2.0 joint.
#[derive(Clone, Copy, Debug)]
pub struct JointInfo {
    /// Canonical H-Anim 2.0 name.
    pub name: &'static str,
    /// Index of the parent joint in [`crate::tables::JOINTS`]; `u16::MAX` for the root.
    pub parent: u16,
    /// Lowest level of articulation (0–4) that contains this joint.
    pub loa: u8,
    /// Default joint centre in metres, humanoid coordinates (+y up, +z forward, +x left).
    pub centre: [f32; 3],
    pub centre_source: CentreSource,
    /// H-Anim 1.x and other alias names.
    pub aliases: &'static [&'static str],
}

/// One H-Anim 2.0 segment.
#[derive(Clone, Copy, Debug)]
pub struct SegmentInfo {
    pub name: &'static str,
    /// Index of the joint the segment hangs from.
    pub joint: u16,
    pub loa: u8,
    pub aliases: &'static [&'static str],
}

/// One H-Anim 2.0 site (feature point).
#[derive(Clone, Copy, Debug)]
pub struct SiteInfo {
    pub name: &'static str,
    /// Name of the segment the site belongs to.
    pub segment: &'static str,
    pub loa: u8,
    pub position: Option<[f32; 3]>,
    pub aliases: &'static [&'static str],
}
