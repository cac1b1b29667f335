//! # floe-body: rigid bodies
//!
//! Shapes (on parry), mass properties, and the state of a rigid body with 6 degrees of freedom
//! (3 in 2D): centre of mass, orientation (a unit quaternion in 3D, an angle in 2D), velocity
//! and angular velocity, with degree-of-freedom locks, prescribed motion and fixed bodies
//! (thesis Robb 2012 §4.1–4.5, METHOD-NOTES §8). The state advances in the same third-order
//! TVD Runge–Kutta stages as the fluid, so the coupled scheme needs no second integrator.
//!
//! Shared sources in `src/shared/` are compiled once per dimension into [`d2`] and [`d3`];
//! shapes and the conversion to parry's types are written per dimension.

// `src/shared/` is compiled once per dimension on purpose (see above).
#![allow(clippy::duplicate_mod)]

macro_rules! dimension_modules {
    () => {
        #[path = "../shared/bodies.rs"]
        pub mod bodies;
        #[path = "../shared/body.rs"]
        pub mod body;
        #[path = "../shared/checks.rs"]
        pub mod checks;
        #[path = "../shared/element_set.rs"]
        pub mod element_set;
        #[path = "../shared/mass.rs"]
        pub mod mass;
        #[path = "../shared/motion.rs"]
        pub mod motion;
        #[path = "../shared/point_query.rs"]
        pub mod point_query;
        pub use bodies::BodySet;
        pub use body::{BodyState, Locks, RigidBody};
        pub use mass::MassProperties;
        pub use motion::{Motion, Trajectory};
        pub use shape::{BodyShape, Shape};
    };
}

/// Rigid bodies in two dimensions (x–z plane; angles counter-clockwise from x towards z).
pub mod d2 {
    pub use floe_math::d2 as math;
    pub use parry2d_f64 as parry;
    dimension_modules!();
    pub mod glue;
    pub mod shape;
    pub mod surface_elements;
    pub mod surface_mesh;
}

/// Rigid bodies in three dimensions.
pub mod d3 {
    pub use floe_math::d3 as math;
    pub use parry3d_f64 as parry;
    dimension_modules!();
    pub mod dilated_disc;
    pub mod glue;
    pub mod shape;
    pub mod surface_elements;
    pub mod surface_mesh;
}
