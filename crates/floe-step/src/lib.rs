//! # floe-step: scenes and time stepping
//!
//! Builds a scene (fluid fills in hydrostatic equilibrium, walls as boundary elements),
//! validates it, and advances it with the third-order TVD Runge–Kutta scheme of
//! METHOD-NOTES §7 on a rayon thread pool of the requested size. A step that produces a
//! non-finite or escaped particle, or a collapsing time step, is rolled back and reported.
//! Shared sources in `src/shared/` are compiled once per dimension into [`d2`] and [`d3`].

// `src/shared/` is compiled once per dimension on purpose (see above).
#![allow(clippy::duplicate_mod)]

pub mod error;
pub use error::{FailureKind, StepError};

macro_rules! dimension_modules {
    () => {
        #[path = "../shared/checkpoint.rs"]
        pub mod checkpoint;
        #[path = "../shared/coupling.rs"]
        pub mod coupling;
        #[path = "../shared/dem.rs"]
        pub mod dem;
        #[path = "../shared/dem_presets.rs"]
        pub mod dem_presets;
        #[path = "../shared/element_pressure.rs"]
        pub mod element_pressure;
        #[path = "../shared/fill.rs"]
        pub mod fill;
        #[path = "../shared/film.rs"]
        pub mod film;
        #[path = "../shared/scene.rs"]
        pub mod scene;
        #[path = "../shared/simulation.rs"]
        pub mod simulation;
        pub use checkpoint::{Checkpoint, DemCheckpoint, MovingBodies};
        pub use dem::DemSimulation;
        pub use scene::SceneBuilder;
        pub use simulation::Simulation;
    };
}

/// Scenes and stepping in two dimensions.
pub mod d2 {
    pub use floe_body::d2 as body;
    pub use floe_contact::d2 as contact;
    pub use floe_math::d2 as math;
    pub use floe_sph::d2 as sph;
    dimension_modules!();
    pub mod presets;
}

/// Scenes and stepping in three dimensions.
pub mod d3 {
    pub use floe_body::d3 as body;
    pub use floe_contact::d3 as contact;
    pub use floe_math::d3 as math;
    pub use floe_sph::d3 as sph;
    dimension_modules!();
    pub mod presets;
}
