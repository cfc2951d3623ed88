//! `dlcs._core.RobotEnv` and `dlcs._core.MazeEnv`: the step-by-step environments behind
//! `dlcs.envs` (Gymnasium). `reset` and `step` return Gymnasium's tuples as they are, so the
//! Python env's step is this one call: it judges the move, advances the world and builds the
//! next observation and the `info` dict.
//!
//! `info` of a step: `correct_moves`, the moves judged correct in the state the move was chosen
//! in (bit d = move d), `correct`, whether the move was one of them, and for the robot's tasks
//! `events` (sim2d's event bits, 1 << 15 = collision).

use dlcs::env::{EnvConfig, EnvTask, PERCEPT_NAMES, PERCEPTS, RobotEnv};
use dlcs::task::SensorProfile;
use lcs_core::tasks::{Environment, Maze, MazeName};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{config_error, controller_error};

/// The bits of `message` (`len` of them, position 1 = the most significant) as an int8 array.
fn bits<'py>(py: Python<'py>, message: u64, len: usize) -> Bound<'py, PyArray1<i8>> {
    let mut out = [0i8; 64];
    for (k, b) in out[..len].iter_mut().enumerate() {
        *b = (message >> (len - 1 - k) & 1) as i8;
    }
    PyArray1::from_slice(py, &out[..len])
}

fn move_of(action: i64) -> PyResult<u8> {
    u8::try_from(action)
        .ok()
        .filter(|&a| a < 8)
        .ok_or_else(|| PyValueError::new_err(format!("action {action}: expected a move in 0..8")))
}

/// A step's `info`: the correct set of the state the move `dir` was chosen in, and whether the
/// move was in it.
fn step_info<'py>(py: Python<'py>, correct_moves: u8, dir: u8) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(intern!(py, "correct_moves"), correct_moves)?;
    d.set_item(intern!(py, "correct"), correct_moves >> dir & 1 == 1)?;
    Ok(d)
}

/// Gymnasium's step tuple: (observation, reward, terminated, truncated, info).
type StepTuple<'py> = (Bound<'py, PyAny>, f64, bool, bool, Bound<'py, PyDict>);

#[pyclass(module = "dlcs._core", name = "RobotEnv")]
pub struct PyRobotEnv {
    env: RobotEnv,
    raw: bool,
    observation: &'static str,
}

impl PyRobotEnv {
    fn obs<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        if self.raw {
            let p = self.env.percepts();
            let f: [f32; PERCEPTS] = std::array::from_fn(|k| p[k] as f32);
            PyArray1::from_slice(py, &f).into_any()
        } else {
            bits(py, self.env.message(), self.env.message_len()).into_any()
        }
    }
}

#[pymethods]
impl PyRobotEnv {
    /// `task`: chase | avoid | escape | robot; `observation`: message (the controller's message
    /// bits under the config's `task.sensors`) | thesis | feasible (the same with
    /// `task.sensors` set to that profile) | raw (percepts); `max_steps`: None = the config's
    /// phase length.
    #[new]
    #[pyo3(signature = (config_json, task, *, observation = "message", max_steps = None, p_blocked = 1.0, seed = 0))]
    fn new(
        config_json: &str,
        task: &str,
        observation: &str,
        max_steps: Option<u64>,
        p_blocked: f64,
        seed: u64,
    ) -> PyResult<Self> {
        let task = EnvTask::parse(task).ok_or_else(|| {
            config_error(format!(
                "task '{task}': expected one of chase, avoid, escape, robot"
            ))
        })?;
        let (sensors, raw, observation) = match observation {
            "message" => (None, false, "message"),
            "thesis" => (Some(SensorProfile::Thesis), false, "thesis"),
            "feasible" => (Some(SensorProfile::Feasible), false, "feasible"),
            "path" => (Some(SensorProfile::Path), false, "path"),
            "raw" => (None, true, "raw"),
            other => {
                return Err(config_error(format!(
                    "observation '{other}': expected one of message, thesis, feasible, path, raw"
                )));
            }
        };
        let mut config =
            dlcs::ExperimentConfig::from_json_str(config_json).map_err(controller_error)?;
        // A named profile is the config's `task.sensors`: the env has no encoder of its own
        // (docs/DECISIONS.md R4).
        if let Some(sensors) = sensors {
            config.task.sensors = sensors;
            config.lcs.fit_to(&config.task);
        }
        let env = EnvConfig {
            task,
            max_steps,
            p_blocked,
        };
        let env = RobotEnv::new(&config, env, seed).map_err(controller_error)?;
        Ok(Self {
            env,
            raw,
            observation,
        })
    }

    /// Start an episode (fresh streams of `seed`, or go on with them): `(observation, {})`.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> (Bound<'py, PyAny>, Bound<'py, PyDict>) {
        self.env.reset(seed);
        (self.obs(py), PyDict::new(py))
    }

    /// One move: `(observation, reward, False, truncated, info)`; the robot's tasks never
    /// terminate, an episode ends by truncation after `max_steps` moves.
    fn step<'py>(&mut self, py: Python<'py>, action: i64) -> PyResult<StepTuple<'py>> {
        let dir = move_of(action)?;
        let st = self.env.step(dir);
        let info = step_info(py, st.correct_moves, dir)?;
        info.set_item(intern!(py, "events"), st.events)?;
        Ok((self.obs(py), st.reward, false, st.truncated, info))
    }

    /// The current observation.
    fn observe<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.obs(py)
    }

    /// The moves judged correct in the current state (bit d = move d).
    fn correct_moves(&self) -> u8 {
        self.env.correct_moves()
    }

    #[getter]
    fn task(&self) -> &'static str {
        self.env.config().task.name()
    }

    #[getter]
    fn observation(&self) -> &'static str {
        self.observation
    }

    /// Length of the observation vector.
    #[getter]
    fn observation_len(&self) -> usize {
        if self.raw {
            PERCEPTS
        } else {
            self.env.message_len()
        }
    }

    #[getter]
    fn t(&self) -> u64 {
        self.env.t()
    }

    #[getter]
    fn max_steps(&self) -> u64 {
        self.env.max_steps()
    }

    /// Bounds of the raw percepts: (low, high) float32 arrays.
    fn percept_bounds<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
        let (lo, hi) = self.env.percept_bounds();
        let f = |v: [f64; PERCEPTS]| v.map(|x| x as f32);
        (
            PyArray1::from_slice(py, &f(lo)),
            PyArray1::from_slice(py, &f(hi)),
        )
    }

    /// Names of the raw percepts, in order.
    #[staticmethod]
    fn percept_names() -> Vec<&'static str> {
        PERCEPT_NAMES.to_vec()
    }

    /// The world state: `robot` and `object` (x, y) (the object is the prey, or the predator
    /// while `danger`; meaningless while `carrying`), `carrying`, `danger`.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.env.world().state();
        let d = PyDict::new(py);
        d.set_item("robot", (s.robot.x, s.robot.y))?;
        d.set_item("object", (s.object.x, s.object.y))?;
        d.set_item("carrying", s.carrying)?;
        d.set_item("danger", s.danger())?;
        Ok(d)
    }
}

#[pyclass(module = "dlcs._core", name = "MazeEnv")]
pub struct PyMazeEnv {
    name: MazeName,
    maze: Maze,
    t: u64,
    max_steps: u64,
}

#[pymethods]
impl PyMazeEnv {
    /// One of lcs-core's mazes (woods1, woods2, maze4, maze5, maze6, woods14); episodes end at
    /// food or after `max_steps` moves.
    #[new]
    #[pyo3(signature = (name, *, max_steps = 50, seed = 0))]
    fn new(name: &str, max_steps: u64, seed: u64) -> PyResult<Self> {
        let maze_name = MazeName::parse(name).ok_or_else(|| {
            let all: Vec<_> = MazeName::ALL.iter().map(|m| m.as_str()).collect();
            config_error(format!("maze '{name}': expected one of {}", all.join(", ")))
        })?;
        if max_steps == 0 {
            return Err(config_error("max_steps = 0: expected at least 1 step"));
        }
        let mut maze = Maze::named(maze_name, seed);
        maze.reset();
        Ok(Self {
            name: maze_name,
            maze,
            t: 0,
            max_steps,
        })
    }

    /// A new problem on a random start cell (start draws from `seed`, or going on):
    /// `(observation, {})`.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> (Bound<'py, PyArray1<i8>>, Bound<'py, PyDict>) {
        if let Some(seed) = seed {
            self.maze = Maze::named(self.name, seed);
        }
        self.maze.reset();
        self.t = 0;
        (self.observe(py), PyDict::new(py))
    }

    /// One move: `(observation, reward, terminated, truncated, info)`; terminated = food
    /// reached, truncated = `max_steps` moves without it.
    fn step<'py>(&mut self, py: Python<'py>, action: i64) -> PyResult<StepTuple<'py>> {
        let dir = move_of(action)?;
        let correct = self.maze.correct_moves();
        let out = self.maze.execute(u64::from(dir));
        self.t += 1;
        let truncated = !out.terminal && self.t >= self.max_steps;
        let info = step_info(py, correct, dir)?;
        Ok((
            self.observe(py).into_any(),
            out.reward,
            out.terminal,
            truncated,
            info,
        ))
    }

    /// The current observation.
    fn observe<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i8>> {
        bits(py, self.maze.message()[0], self.maze.message_len())
    }

    /// The moves on a shortest path to food from the current cell (bit d = move d).
    fn correct_moves(&self) -> u8 {
        self.maze.correct_moves()
    }

    #[getter]
    fn name(&self) -> &'static str {
        self.name.as_str()
    }

    #[getter]
    fn observation_len(&self) -> usize {
        self.maze.message_len()
    }

    #[getter]
    fn max_steps(&self) -> u64 {
        self.max_steps
    }

    /// (x, y) of the animat, y growing southwards.
    #[getter]
    fn position(&self) -> (usize, usize) {
        self.maze.position()
    }

    /// Mean fewest steps to food over the start cells (the published optimum).
    #[getter]
    fn optimum(&self) -> f64 {
        self.maze.optimum()
    }

    /// The map, one string per row ('.' empty, 'O'/'Q' obstacles, 'F'/'G' food).
    #[getter]
    fn map(&self) -> Vec<&'static str> {
        self.name.map().lines().collect()
    }
}
