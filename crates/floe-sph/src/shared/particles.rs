//! Fluid particles as a structure of arrays (thesis §3.9: position, weight, mass, momentum).

use super::math::Vector;
use crate::config::Transport;

/// The conserved state of every fluid particle. Index `a` addresses the same particle in every
/// array; `id` is the particle's number at creation, stable across the reordering that keeps
/// neighbours close in memory.
#[derive(Clone, Debug, Default)]
pub struct Particles {
    /// Positions x_a \[m\].
    pub position: Vec<Vector>,
    /// Weights ω_a (volumes) [m^d].
    pub volume: Vec<f64>,
    /// Masses m_a = ρ_a ω_a \[kg\] (per metre of span in 2D).
    pub mass: Vec<f64>,
    /// Momenta m_a u_a.
    pub momentum: Vec<Vector>,
    /// Transport velocity law of each particle.
    pub transport: Vec<Transport>,
    /// Creation number of each particle.
    pub id: Vec<u32>,
}

/// Time derivatives of [`Particles`]' evolving arrays (the right-hand side of 3.70).
#[derive(Clone, Debug, Default)]
pub struct Derivatives {
    /// dx/dt = u0.
    pub position: Vec<Vector>,
    /// dω/dt.
    pub volume: Vec<f64>,
    /// dm/dt.
    pub mass: Vec<f64>,
    /// d(mu)/dt, gravity included.
    pub momentum: Vec<Vector>,
}

impl Derivatives {
    /// Zeroed derivatives for `n` particles.
    pub fn zeros(n: usize) -> Self {
        Self {
            position: vec![Vector::zeros(); n],
            volume: vec![0.0; n],
            mass: vec![0.0; n],
            momentum: vec![Vector::zeros(); n],
        }
    }
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Appends one particle at rest.
    pub fn push(&mut self, x: Vector, volume: f64, density: f64, transport: Transport) {
        self.id.push(self.position.len() as u32);
        self.position.push(x);
        self.volume.push(volume);
        self.mass.push(density * volume);
        self.momentum.push(Vector::zeros());
        self.transport.push(transport);
    }

    /// Velocity u_a = (m u)_a / m_a.
    #[inline]
    pub fn velocity(&self, a: usize) -> Vector {
        self.momentum[a] / self.mass[a]
    }

    /// Density ρ_a = m_a / ω_a.
    #[inline]
    pub fn density(&self, a: usize) -> f64 {
        self.mass[a] / self.volume[a]
    }

    /// Total mass Σ m_a.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// Total momentum Σ m_a u_a.
    pub fn total_momentum(&self) -> Vector {
        self.momentum.iter().fold(Vector::zeros(), |s, p| s + p)
    }

    /// Reorders every array so that new index `k` holds old particle `order[k]`.
    pub fn permute(&mut self, order: &[u32]) {
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            let permuted: Vec<T> = order.iter().map(|&i| v[i as usize]).collect();
            *v = permuted;
        }
        apply(&mut self.position, order);
        apply(&mut self.volume, order);
        apply(&mut self.mass, order);
        apply(&mut self.momentum, order);
        apply(&mut self.transport, order);
        apply(&mut self.id, order);
    }

    /// `self = α·a + β·(b + Δt·d)`, the update of every Runge–Kutta stage (METHOD-NOTES §7).
    pub fn combine(&mut self, alpha: f64, a: &Particles, beta: f64, b: &Particles, dt: f64, d: &Derivatives) {
        use rayon::prelude::*;
        self.position
            .par_iter_mut()
            .zip(self.momentum.par_iter_mut())
            .zip(self.volume.par_iter_mut().zip(self.mass.par_iter_mut()))
            .enumerate()
            .with_min_len(1024)
            .for_each(|(i, ((x, p), (w, m)))| {
                *x = a.position[i] * alpha + (b.position[i] + d.position[i] * dt) * beta;
                *p = a.momentum[i] * alpha + (b.momentum[i] + d.momentum[i] * dt) * beta;
                *w = alpha * a.volume[i] + beta * (b.volume[i] + dt * d.volume[i]);
                *m = alpha * a.mass[i] + beta * (b.mass[i] + dt * d.mass[i]);
            });
    }
}
