//! # floe-sph: the weakly compressible SPH-ALE fluid
//!
//! Particles with weights (volumes) exchange mass and momentum through a Riemann problem solved
//! at every pair midpoint (Vila 1999, Marongiu et al. 2010; thesis Robb 2012 §3.8–3.9). Walls are
//! boundary surface elements whose pressure comes from a partial Riemann problem.
//! Conventions (signs, factors) are those of `METHOD-NOTES.md` §1–6.
//!
//! Everything that depends on the dimension is written once in `src/shared/` and compiled twice,
//! into [`d2`] and [`d3`], each with its own `math` module (`floe_math::d2` / `floe_math::d3`).
//! Dimension-free pieces (equation of state, 1D Riemann solvers, settings) live at the root.

// `src/shared/` is compiled once per dimension on purpose (see above).
#![allow(clippy::duplicate_mod)]

#[macro_use]
mod profiling;
pub mod config;
pub mod eos;
pub mod limiter;
pub mod riemann;

pub use config::{
    BodyTorque, FluidConfig, GradientKind, KernelKind, Limiter, Order, RiemannKind, Transport, WallTreatment,
};
pub use eos::Tait;

/// Modules compiled once per dimension, from the same files.
macro_rules! dimension_modules {
    () => {
        #[path = "../shared/elements.rs"]
        pub mod elements;
        #[path = "../shared/fluxes.rs"]
        pub mod fluxes;
        #[path = "../shared/gradient.rs"]
        pub mod gradient;
        #[path = "../shared/kernel.rs"]
        pub mod kernel;
        #[path = "../shared/neighbours.rs"]
        pub mod neighbours;
        #[path = "../shared/particles.rs"]
        pub mod particles;
        pub use self::math::periodic;
        #[path = "../shared/primitives.rs"]
        pub mod primitives;
        #[path = "../shared/rhs.rs"]
        pub mod rhs;
        #[path = "../shared/wall_fraction.rs"]
        pub mod wall_fraction;
    };
}

/// The fluid in two dimensions (x–z plane).
pub mod d2 {
    pub use floe_math::d2 as math;
    dimension_modules!();
    pub mod element_quadrature;
    pub mod wall_shapes;
}

/// The fluid in three dimensions.
pub mod d3 {
    pub use floe_math::d3 as math;
    dimension_modules!();
    pub mod element_quadrature;
    pub mod wall_shapes;
}
