//! Runs: one, many, or one advanced step by step. The loops run in Rust with the GIL
//! released; between chunks of steps the binding looks for Ctrl-C and calls progress.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use slung_core::sim::Pacer;
use slung_core::{Outcome, RunConfig, RunStatus, Simulation};

use crate::convert::{log_arrays, log_schema, to_value};
use crate::errors;

/// A run configuration from Python data; errors name the parameter by its path.
pub fn read_config(
    py: Python<'_>,
    config: &Bound<'_, PyAny>,
    context: Option<&str>,
) -> PyResult<RunConfig> {
    let value = to_value(config).map_err(|e| errors::in_context(py, e, context))?;
    RunConfig::from_value(&value)
        .map_err(|e| errors::with_given_value(py, errors::to_py_from(py, &e, context), config, ""))
}

/// A validated, built run.
pub fn build(
    py: Python<'_>,
    config: &Bound<'_, PyAny>,
    context: Option<&str>,
) -> PyResult<Simulation> {
    Simulation::new(read_config(py, config, context)?)
        .map_err(|e| errors::with_given_value(py, errors::to_py_from(py, &e, context), config, ""))
}

/// An outcome as a dict: `fields` (name -> array), `schema` (name -> unit, labels, ...),
/// `status`, `error` (the exception of a failure, not raised), `keyboard_interrupt`,
/// `slack_time`, `min_tension`, `steps`, `final_state`, `cable_events` (dicts of `time`,
/// `taut`, `energy_lost`).
pub fn outcome_dict(
    py: Python<'_>,
    outcome: Outcome,
    keyboard_interrupt: bool,
) -> PyResult<PyObject> {
    let out = PyDict::new(py);
    out.set_item("schema", log_schema(py, outcome.log.specs())?)?;
    out.set_item("fields", log_arrays(py, outcome.log)?)?;
    out.set_item("status", outcome.status.as_str())?;
    let error = outcome
        .failure
        .map(|e| errors::to_py(py, e).into_value(py).into_any());
    out.set_item("error", error)?;
    out.set_item("keyboard_interrupt", keyboard_interrupt)?;
    out.set_item("slack_time", outcome.slack_time)?;
    out.set_item("min_tension", outcome.min_tension)?;
    out.set_item("steps", outcome.steps)?;
    out.set_item("final_state", PyArray1::from_vec(py, outcome.final_state))?;
    let events = outcome
        .cable_events
        .iter()
        .map(|e| {
            let d = PyDict::new(py);
            d.set_item("time", e.time)?;
            d.set_item("taut", e.taut)?;
            d.set_item("energy_lost", e.energy_lost)?;
            Ok(d)
        })
        .collect::<PyResult<Vec<_>>>()?;
    out.set_item("cable_events", events)?;
    Ok(out.into_any().unbind())
}

/// The names of the run statuses, in the core's order.
#[pyfunction]
pub fn run_statuses() -> Vec<&'static str> {
    RunStatus::ALL.iter().map(RunStatus::as_str).collect()
}

/// Runs one simulation described by `config` (see `slung.simulate`) with the GIL
/// released. `progress(done, total)` is called about 100 times with strictly increasing
/// `done` and may return False to stop the run (it is not called again after that); an
/// exception it raises stops the run and is re-raised. The run advances in chunks of
/// about 20 ms (`Pacer`), between which Ctrl-C is looked for: it stops the run within
/// about 20 ms, and the outcome then says `keyboard_interrupt`.
#[pyfunction]
#[pyo3(signature = (config, progress=None))]
pub fn simulate(
    py: Python<'_>,
    config: &Bound<'_, PyAny>,
    progress: Option<PyObject>,
) -> PyResult<PyObject> {
    let mut sim = build(py, config, None)?;
    sim.keep_log_in_memory().map_err(|e| errors::to_py(py, e))?;
    let total = sim.steps();
    let every = (total / 100).max(1);
    let mut next_progress = every;
    let mut keyboard = false;
    let mut reported: Option<usize> = None;
    let mut report = |py: Python<'_>, sim: &mut Simulation| -> PyResult<()> {
        let done = sim.steps_done();
        if let (Some(cb), false) = (&progress, reported == Some(done)) {
            reported = Some(done);
            let go = cb.call1(py, (done, total))?;
            if matches!(go.extract::<bool>(py), Ok(false)) {
                sim.interrupt();
            }
        }
        Ok(())
    };
    let mut stopped = false;
    let mut pacer = Pacer::default();
    loop {
        let limit = next_progress.saturating_sub(sim.steps_done());
        if py.allow_threads(|| pacer.advance(&mut sim, limit)) {
            break;
        }
        if py.check_signals().is_err() {
            keyboard = true;
            sim.interrupt();
            stopped = true;
        } else if sim.steps_done() >= next_progress {
            next_progress += every;
            report(py, &mut sim)?;
            stopped = sim.is_finished();
        }
    }
    if !stopped {
        report(py, &mut sim)?;
    }
    outcome_dict(py, sim.finish(), keyboard)
}

/// Runs many configurations across `threads` worker threads (0: one per core) with the
/// GIL released. Returns the outcome dicts in order (None for runs a Ctrl-C kept from
/// starting) and whether Ctrl-C stopped the batch. Every 20 ms the calling thread looks
/// for Ctrl-C (signals reach the main thread only) and at `stop.is_set()` (a
/// `threading.Event` another thread sets to stop the batch as Ctrl-C would); runs then
/// stop within about 20 ms (`Pacer`). A configuration error, or a run whose log would
/// exceed its `settings.max_log_bytes`, raises ParameterError naming the run
/// (`run 3: ...`) before anything runs.
#[pyfunction]
#[pyo3(signature = (configs, threads=0, stop=None))]
pub fn simulate_batch(
    py: Python<'_>,
    configs: Vec<Bound<'_, PyAny>>,
    threads: usize,
    stop: Option<PyObject>,
) -> PyResult<(Vec<PyObject>, bool)> {
    let sims = configs
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let context = format!("run {i}");
            let sim = build(py, c, Some(&context))?;
            sim.check_memory()
                .map_err(|e| errors::to_py_from(py, &e, Some(&context)))?;
            Ok(sim)
        })
        .collect::<PyResult<Vec<_>>>()?;
    let stopping = AtomicBool::new(false);
    let mut keyboard = false;
    let asked_to_stop = |py: Python<'_>| {
        py.check_signals().is_err()
            || stop.as_ref().is_some_and(|event| {
                event
                    .call_method0(py, "is_set")
                    .and_then(|set| set.is_truthy(py))
                    .unwrap_or(true)
            })
    };
    let outcomes = py.allow_threads(|| {
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| slung_core::run_many(sims, threads, &stopping));
            while !worker.is_finished() {
                std::thread::sleep(Duration::from_millis(20));
                if !keyboard && Python::with_gil(asked_to_stop) {
                    keyboard = true;
                    stopping.store(true, Ordering::Relaxed);
                }
            }
            worker.join()
        })
    });
    let outcomes = outcomes.map_err(|_| {
        pyo3::exceptions::PyRuntimeError::new_err("slung: a batch worker thread panicked")
    })?;
    let dicts = outcomes
        .into_iter()
        .enumerate()
        .map(|(i, o)| match o {
            Ok(outcome) => {
                // Only the runs Ctrl-C cut short are interrupted; the others completed.
                let cut = keyboard && outcome.status == RunStatus::Interrupted;
                outcome_dict(py, outcome, cut)
            }
            Err(slung_core::SlungError::Interrupted { .. }) => Ok(py.None()),
            Err(e) => Err(errors::to_py_from(py, &e, Some(&format!("run {i}")))),
        })
        .collect::<PyResult<Vec<_>>>()?;
    Ok((dicts, keyboard))
}

/// A run that is advanced step by step: `advance(n)` (GIL released), `take_log()` for the
/// rows logged since the last call, `finish()` for the outcome.
#[pyclass(module = "slung._core", name = "Run")]
pub struct Run {
    sim: Option<Simulation>,
}

impl Run {
    fn sim(&mut self) -> PyResult<&mut Simulation> {
        self.sim
            .as_mut()
            .ok_or_else(|| pyo3::exceptions::PyRuntimeError::new_err("this run has been finished"))
    }
}

#[pymethods]
impl Run {
    /// Validates `config` (as for `simulate`) and builds the run. With `keep_log`, the
    /// whole log must fit `settings.max_log_bytes` and is reserved up front.
    #[new]
    #[pyo3(signature = (config, keep_log=true))]
    fn new(py: Python<'_>, config: &Bound<'_, PyAny>, keep_log: bool) -> PyResult<Self> {
        let mut sim = build(py, config, None)?;
        if keep_log {
            sim.keep_log_in_memory().map_err(|e| errors::to_py(py, e))?;
        }
        Ok(Run { sim: Some(sim) })
    }

    /// Takes up to `steps` integration steps with the GIL released; returns whether the
    /// run has finished. Ctrl-C (looked for every 20 ms or so) stops the run (it is then
    /// finished, as interrupted) and raises KeyboardInterrupt.
    fn advance(&mut self, py: Python<'_>, steps: usize) -> PyResult<bool> {
        let sim = self.sim()?;
        let mut left = steps;
        let mut pacer = Pacer::default();
        while left > 0 {
            let before = sim.steps_done();
            if py.allow_threads(|| pacer.advance(sim, left)) {
                return Ok(true);
            }
            left -= sim.steps_done() - before;
            if left > 0 {
                if let Err(e) = py.check_signals() {
                    sim.interrupt();
                    return Err(e);
                }
            }
        }
        Ok(sim.is_finished())
    }

    /// The rows logged since the last call, as arrays by field name.
    fn take_log<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let log = self.sim()?.take_log();
        log_arrays(py, log)
    }

    /// The fields the run records (unit, labels, shape, ...).
    fn log_schema<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let specs = self.sim()?.log_fields().to_vec();
        log_schema(py, &specs)
    }

    /// Replaces the controller's command (the open loop's actuator rates, the FT-MSSC's
    /// position set-point).
    fn set_command(&mut self, py: Python<'_>, command: Vec<f64>) -> PyResult<()> {
        self.sim()?
            .set_command(&command)
            .map_err(|e| errors::to_py(py, e))
    }

    /// Ends the run as interrupted at the current time.
    fn interrupt(&mut self) -> PyResult<()> {
        self.sim()?.interrupt();
        Ok(())
    }

    /// The outcome (as `simulate` returns it) with the rows not yet taken; the run
    /// cannot be used afterwards.
    fn finish(&mut self, py: Python<'_>) -> PyResult<PyObject> {
        let sim = self.sim.take().ok_or_else(|| {
            pyo3::exceptions::PyRuntimeError::new_err("this run has been finished")
        })?;
        outcome_dict(py, sim.finish(), false)
    }

    /// Simulated time reached [s].
    #[getter]
    fn time(&mut self) -> PyResult<f64> {
        Ok(self.sim()?.time())
    }

    /// Integration steps taken.
    #[getter]
    fn steps_done(&mut self) -> PyResult<usize> {
        Ok(self.sim()?.steps_done())
    }

    /// Integration steps of the whole run.
    #[getter]
    fn steps(&mut self) -> PyResult<usize> {
        Ok(self.sim()?.steps())
    }

    #[getter]
    fn finished(&mut self) -> PyResult<bool> {
        Ok(self.sim()?.is_finished())
    }

    /// The payload position [m], world frame, at the current state.
    #[getter]
    fn payload_position(&mut self) -> PyResult<[f64; 3]> {
        let sim = self.sim()?;
        let p = sim.plant().payload_position(sim.state());
        Ok([p[0], p[1], p[2]])
    }

    /// The current state (plant, then controller states).
    #[getter]
    fn state<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_slice(py, self.sim()?.state()))
    }
}
