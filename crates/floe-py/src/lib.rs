//! Python bindings of floe, compiled by maturin into `floe._core`. This crate only converts
//! types, releases the GIL around long calls and maps errors; the physics lives in
//! `floe-sph`, `floe-body`, `floe-contact` and `floe-step`, the argument checking in the Python package.

mod bodies;
mod checkpoint;
mod convert;
mod dimension;
mod run;
mod shapes;

use pyo3::prelude::*;

pyo3::create_exception!(_core, SimulationError, pyo3::exceptions::PyRuntimeError, "A run stopped because the state became invalid (NaN, escaped particle, collapsing time step); the last good state is kept.");

dimension::dimension_bindings!(d2, Scene2D, Simulation2D, "Scene2D", "Simulation2D");
dimension::dimension_bindings!(d3, Scene3D, Simulation3D, "Scene3D", "Simulation3D");

/// The compiled core of floe.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add_class::<Scene2D>()?;
    m.add_class::<Scene3D>()?;
    m.add_class::<Simulation2D>()?;
    m.add_class::<Simulation3D>()?;
    m.add_class::<bodies::BodySimulation2D>()?;
    m.add_class::<bodies::BodySimulation3D>()?;
    m.add_function(wrap_pyfunction!(shapes::polyline_elements, m)?)?;
    m.add_function(wrap_pyfunction!(shapes::mesh_elements, m)?)?;
    m.add_function(wrap_pyfunction!(shapes::mesh_signed_volume, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
