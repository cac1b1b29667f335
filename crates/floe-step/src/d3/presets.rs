//! Standard 3D scenes, ready to build (used by the benchmarks).

use super::math::Vector;
use super::SceneBuilder;
use floe_sph::Transport;

/// The dam break of [`crate::d2::presets::dam_break`] extruded one column height along y: the
/// column spans the tank's depth.
pub fn dam_break(dx: f64, height: f64, tank_length: f64) -> Result<SceneBuilder, String> {
    let mut scene = SceneBuilder::new(dx);
    let tank = Vector::new(tank_length * height, height, 2.0 * height);
    scene.add_box_walls(Vector::zeros(), tank, false)?;
    scene.fill_box(Vector::zeros(), Vector::new(2.0 * height, height, height), Transport::Lagrangian)?;
    Ok(scene)
}
