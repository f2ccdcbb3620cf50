//! `import thinning`: the engine from Python.

use pyo3::prelude::*;

#[pymodule]
fn _thinning(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
