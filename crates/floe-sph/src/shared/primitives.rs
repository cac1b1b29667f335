//! Primitive variables (ρ, u, P, c, u0) of every particle, derived from the conserved state
//! once per Runge–Kutta stage.

use super::math::Vector;
use super::particles::Particles;
use crate::config::Transport;
use crate::eos::Tait;
use rayon::prelude::*;

/// Density, velocity, pressure, sound speed and transport velocity of every particle.
#[derive(Clone, Debug, Default)]
pub struct Primitives {
    /// ρ_a = m_a/ω_a.
    pub density: Vec<f64>,
    /// u_a = (mu)_a/m_a.
    pub velocity: Vec<Vector>,
    /// P_a from the Tait EOS (3.28).
    pub pressure: Vec<f64>,
    /// c_a from the Tait EOS.
    pub sound_speed: Vec<f64>,
    /// Transport velocity u0_a: u_a (Lagrangian) or 0 (Eulerian).
    pub transport: Vec<Vector>,
}

impl Primitives {
    /// Fills every array from `particles`.
    pub fn compute(&mut self, particles: &Particles, eos: &Tait) {
        let n = particles.len();
        self.density.resize(n, 0.0);
        self.velocity.resize(n, Vector::zeros());
        self.pressure.resize(n, 0.0);
        self.sound_speed.resize(n, 0.0);
        self.transport.resize(n, Vector::zeros());
        self.density
            .par_iter_mut()
            .zip(self.velocity.par_iter_mut())
            .zip(self.pressure.par_iter_mut().zip(self.sound_speed.par_iter_mut()))
            .zip(self.transport.par_iter_mut())
            .enumerate()
            .with_min_len(2048)
            .for_each(|(a, (((rho, u), (p, c)), u0))| {
                *rho = particles.density(a);
                *u = particles.velocity(a);
                *p = eos.pressure(*rho);
                *c = eos.sound_speed(*rho);
                *u0 = match particles.transport[a] {
                    Transport::Lagrangian => *u,
                    Transport::Eulerian => Vector::zeros(),
                };
            });
    }
}
