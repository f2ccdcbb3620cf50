//! The pointwise bounds one evaluation of the flow returns ([`super::flow`]): what the
//! stabilisation of the schemes needs from the second variation of Psi, and the range of u. The
//! pointwise pass ([`super::pass`]) accumulates them; the flow hands them on.

/// Pointwise bounds from one evaluation.
///
/// The second variation of Psi in a direction v is
/// `int (phi'' + a1'' g1^2 + a2'' g2^2) v^2 + 4 a_i' g_i v d_i v + 2 a_i (d_i v)^2 + 2 beta (Lap v)^2`;
/// with |4 a' g v dv| <= 2|a' g| (v^2 + dv^2) it is bounded by
/// `int s_need v^2 + 2 a_need_i (d_i v)^2 + 2 beta (Lap v)^2`, which is what we store.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// max |phi''| + |a_i''| g_i^2 + 2 |a_i' g_i|
    pub s_need: f64,
    /// max |a1| + |a1' g1|
    pub a1_need: f64,
    /// max |a2| + |a2' g2|
    pub a2_need: f64,
    /// min of u
    pub min_u: f64,
    /// max of u
    pub max_u: f64,
}

impl Bounds {
    pub(super) const EMPTY: Bounds = Bounds {
        s_need: 0.0,
        a1_need: 0.0,
        a2_need: 0.0,
        min_u: f64::INFINITY,
        max_u: f64::NEG_INFINITY,
    };

    pub(super) fn merge(self, o: Bounds) -> Bounds {
        Bounds {
            s_need: self.s_need.max(o.s_need),
            a1_need: self.a1_need.max(o.a1_need),
            a2_need: self.a2_need.max(o.a2_need),
            min_u: self.min_u.min(o.min_u),
            max_u: self.max_u.max(o.max_u),
        }
    }
}
