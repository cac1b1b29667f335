//! # floe-contact: contacts between rigid bodies
//!
//! Two models from the thesis (Robb 2012, chapter 4; METHOD-NOTES §9–10):
//! - *hard-sphere*: instantaneous impulses (4.16–4.29) between bodies of any shape, at the
//!   contact points parry finds, solved by sequential impulses at the end of a step;
//! - *soft-sphere*: linear spring–dashpots with Coulomb friction and a tangential history per
//!   contact (4.30–4.47), for spheres, 2D discs and 3D dilated circular discs.
//!
//! Candidate pairs come from a uniform-grid broad phase. Shared sources in `src/shared/` are
//! compiled once per dimension into [`d2`] and [`d3`].

// `src/shared/` is compiled once per dimension on purpose (see above).
#![allow(clippy::duplicate_mod)]

pub mod material;
#[cfg(test)]
mod test_rng;
pub use material::{ContactModel, Material, MaterialTable, PairMaterial};

macro_rules! dimension_modules {
    () => {
        #[path = "../shared/broad_phase.rs"]
        pub mod broad_phase;
        #[path = "../shared/geometry.rs"]
        pub mod geometry;
        #[path = "../shared/hard.rs"]
        pub mod hard;
        #[path = "../shared/soft.rs"]
        pub mod soft;
        #[path = "../shared/solver.rs"]
        pub mod solver;
        #[path = "../shared/solver_state.rs"]
        pub mod solver_state;
        pub use solver::{ContactRecord, ContactSettings, ContactSolver, STAGE_WEIGHTS};
        pub use solver_state::{ContactState, SoftPairState};
    };
}

/// Contacts in two dimensions (x–z plane).
pub mod d2 {
    pub use floe_body::d2 as body;
    pub use floe_math::d2 as math;
    dimension_modules!();
    pub mod round_pairs;
}

/// Contacts in three dimensions.
pub mod d3 {
    pub use floe_body::d3 as body;
    pub use floe_math::d3 as math;
    dimension_modules!();
    pub mod disc_contact;
    pub mod round_pairs;
}
