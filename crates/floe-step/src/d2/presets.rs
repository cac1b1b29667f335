//! Standard 2D scenes, ready to build (used by the benchmarks).

use super::math::Vector;
use super::SceneBuilder;
use floe_sph::Transport;

/// The dam break of Colagrossi & Landrini (2003): a water column `height` high and twice as
/// wide against the left wall of a closed tank `tank_length × height` long and two heights high.
pub fn dam_break(dx: f64, height: f64, tank_length: f64) -> Result<SceneBuilder, String> {
    let mut scene = SceneBuilder::new(dx);
    scene.add_box_walls(Vector::new(0.0, 0.0), Vector::new(tank_length * height, 2.0 * height), false)?;
    scene.fill_box(Vector::new(0.0, 0.0), Vector::new(2.0 * height, height), Transport::Lagrangian)?;
    Ok(scene)
}
