//! A profiling scope that compiles to nothing unless the `profiling` feature is on.

/// `profile_scope!("name")` prints the wall time of the enclosing scope to stderr when the
/// `profiling` feature is enabled, and expands to nothing otherwise.
#[cfg(feature = "profiling")]
macro_rules! profile_scope {
    ($name:expr) => {
        let _profile_guard = $crate::profiling::Guard::new($name);
    };
}

/// `profile_scope!("name")` expands to nothing without the `profiling` feature.
#[cfg(not(feature = "profiling"))]
macro_rules! profile_scope {
    ($name:expr) => {};
}

/// Prints the time between its creation and its drop.
#[cfg(feature = "profiling")]
pub struct Guard {
    name: &'static str,
    start: std::time::Instant,
}

#[cfg(feature = "profiling")]
impl Guard {
    /// Starts timing `name`.
    pub fn new(name: &'static str) -> Self {
        Self { name, start: std::time::Instant::now() }
    }
}

#[cfg(feature = "profiling")]
impl Drop for Guard {
    fn drop(&mut self) {
        eprintln!("[profile] {}: {:.3} ms", self.name, self.start.elapsed().as_secs_f64() * 1e3);
    }
}
