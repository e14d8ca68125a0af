//! gaitlab's environment for Python: the `gaitlab` package's `_gaitlab`
//! module. Rust owns the environment (the same `GaitEnv` the trainer
//! steps); python/gaitlab/__init__.py wraps it in gymnasium's API. `VecEnv`
//! steps N environments on Rust threads; each environment's numbers do not
//! depend on the thread count.

use std::path::Path;
use std::sync::{Arc, Mutex};

use gaitlab::env::{vec_env::env_seed, GaitEnv, Step, Term, TrajectoryGenerator};
use gaitlab::experiment::ExperimentConfig;
use gaitlab::ftg::Ftg;
use gaitlab::robot::Quadruped;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

fn err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The environments an experiment's text describes, with its default
/// generator (`ftg:`, fitted as a fixed-FTG arm's) or none.
fn build(yaml: &str, origin: &str, generator: bool, n: usize) -> PyResult<Vec<GaitEnv>> {
    let cfg = ExperimentConfig::from_text(yaml, Path::new(origin)).map_err(err)?;
    let robot = Arc::new(Quadruped::load(&cfg.env.sim).map_err(err)?);
    let ftg = if generator {
        let f = Ftg::fit(cfg.ftg.clone()).map_err(err)?;
        Some(Arc::new(f) as Arc<dyn TrajectoryGenerator>)
    } else {
        None
    };
    envs(&cfg.env, &robot, ftg, n)
}

/// `n` environments of one world and generator (each seeded 0, as the
/// trainer's first).
fn envs(
    env: &gaitlab::env::EnvConfig,
    robot: &Arc<Quadruped>,
    ftg: Option<Arc<dyn TrajectoryGenerator>>,
    n: usize,
) -> PyResult<Vec<GaitEnv>> {
    (0..n)
        .map(|i| {
            let mut e = GaitEnv::new(env.clone(), robot.clone(), 0, i).map_err(err)?;
            e.set_generator(ftg.clone());
            Ok(e)
        })
        .collect()
}

/// A finished job's environments (RUN_DIR/ALG/seedK): its experiment's
/// world and its own generator (an ES arm's last; none for an arm without).
fn build_from_job(job: &str, n: usize) -> PyResult<Vec<GaitEnv>> {
    let w = gaitlab::results::export::stored_world(Path::new(job)).map_err(err)?;
    let ftg = w
        .state
        .ftg
        .map(|f| Arc::new(f) as Arc<dyn TrajectoryGenerator>);
    envs(&w.cfg.env, &w.robot, ftg, n)
}

/// One step for Python: observation, reward, terminated, truncated, the end
/// reason's name, and the weighted reward terms before scaling.
type StepOut = (
    Vec<f64>,
    f64,
    bool,
    bool,
    Option<&'static str>,
    Vec<(&'static str, f64)>,
);

fn step_out(s: Step) -> StepOut {
    let terms = Term::ALL.iter().map(|&t| (t.name(), s.terms[t])).collect();
    (
        s.obs.to_vec(),
        s.reward,
        s.terminated,
        s.truncated,
        s.end.map(|e| e.name()),
        terms,
    )
}

/// One environment.
#[pyclass(name = "Env", module = "gaitlab._gaitlab")]
struct PyEnv {
    /// A `GaitEnv` is Send, not Sync (its Bullet world); Python reaches
    /// it through `&mut self` only, so the lock is never contended.
    env: Mutex<GaitEnv>,
}

#[pymethods]
impl PyEnv {
    /// `yaml`: an experiment file's text; `origin` names it in errors.
    #[new]
    fn new(yaml: &str, origin: &str, generator: bool) -> PyResult<Self> {
        let env = build(yaml, origin, generator, 1)?
            .pop()
            .expect("one environment");
        Ok(Self {
            env: Mutex::new(env),
        })
    }

    /// The world a finished job trained in, with its own generator.
    #[staticmethod]
    fn from_job(job: &str) -> PyResult<Self> {
        let env = build_from_job(job, 1)?.pop().expect("one environment");
        Ok(Self {
            env: Mutex::new(env),
        })
    }

    /// Back to the start; `seed` restarts the environment's stream first.
    #[pyo3(signature = (seed=None))]
    fn reset(&mut self, seed: Option<u64>) -> PyResult<Vec<f64>> {
        let env = self.env.get_mut().map_err(err)?;
        if let Some(s) = seed {
            env.reseed(s);
        }
        Ok(env.reset().map_err(err)?.to_vec())
    }

    fn step(&mut self, action: Vec<f64>) -> PyResult<StepOut> {
        let env = self.env.get_mut().map_err(err)?;
        Ok(step_out(env.step(&action).map_err(err)?))
    }

    #[getter]
    fn episode_steps(&self) -> PyResult<usize> {
        Ok(self.env.lock().map_err(err)?.config.episode_steps)
    }

    #[getter]
    fn control_dt(&self) -> PyResult<f64> {
        Ok(self.env.lock().map_err(err)?.control_dt())
    }

    /// The base's position in the world now, m.
    fn base_position(&self) -> PyResult<[f64; 3]> {
        Ok(self.env.lock().map_err(err)?.state().base.position)
    }
}

/// N environments stepped together on Rust threads; an environment whose
/// episode ends is reset in the same step (its last observation is
/// returned beside the new one).
#[pyclass(name = "VecEnv", module = "gaitlab._gaitlab")]
struct PyVecEnv {
    /// Locked as `PyEnv`'s is (never contended).
    envs: Mutex<Vec<GaitEnv>>,
    pool: rayon::ThreadPool,
}

#[pymethods]
impl PyVecEnv {
    #[new]
    #[pyo3(signature = (yaml, origin, generator, num_envs, threads=None))]
    fn new(
        yaml: &str,
        origin: &str,
        generator: bool,
        num_envs: usize,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(err("num_envs must be >= 1"));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build()
            .map_err(err)?;
        Ok(Self {
            envs: Mutex::new(build(yaml, origin, generator, num_envs)?),
            pool,
        })
    }

    /// Every environment back to its start; `seed` seeds environment i
    /// with gaitlab's `env_seed(seed, i)`.
    #[pyo3(signature = (seed=None))]
    fn reset(&mut self, py: Python<'_>, seed: Option<u64>) -> PyResult<Vec<Vec<f64>>> {
        let envs = self.envs.get_mut().map_err(err)?;
        let pool = &self.pool;
        py.detach(|| {
            pool.install(|| {
                envs.par_iter_mut()
                    .enumerate()
                    .map(|(i, e)| {
                        if let Some(s) = seed {
                            e.reseed(env_seed(s, i));
                        }
                        e.reset().map(|o| o.to_vec()).map_err(|x| x.to_string())
                    })
                    .collect::<Result<Vec<_>, String>>()
            })
        })
        .map_err(err)
    }

    /// One step of every environment: per environment, `step`'s outcome
    /// and, when its episode ended, its last observation (the first value
    /// is then the reset's).
    fn step(
        &mut self,
        py: Python<'_>,
        actions: Vec<Vec<f64>>,
    ) -> PyResult<Vec<(StepOut, Option<Vec<f64>>)>> {
        let envs = self.envs.get_mut().map_err(err)?;
        if actions.len() != envs.len() {
            return Err(err(format!(
                "{} actions for {} environments",
                actions.len(),
                envs.len()
            )));
        }
        let pool = &self.pool;
        py.detach(|| {
            pool.install(|| {
                envs.par_iter_mut()
                    .zip(actions)
                    .map(|(e, a)| {
                        let s = e.step(&a).map_err(|x| x.to_string())?;
                        let mut out = step_out(s);
                        let last = if out.2 || out.3 {
                            let fresh = e.reset().map_err(|x| x.to_string())?.to_vec();
                            Some(std::mem::replace(&mut out.0, fresh))
                        } else {
                            None
                        };
                        Ok((out, last))
                    })
                    .collect::<Result<Vec<_>, String>>()
            })
        })
        .map_err(err)
    }

    #[getter]
    fn num_envs(&self) -> PyResult<usize> {
        Ok(self.envs.lock().map_err(err)?.len())
    }
}

#[pymodule]
fn _gaitlab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyEnv>()?;
    m.add_class::<PyVecEnv>()?;
    m.add("OBS_DIM", gaitlab::env::OBS_DIM)?;
    m.add("ACTION_DIM", gaitlab::robot::MOTORS)?;
    m.add("TERMS", Term::ALL.map(|t| t.name()).to_vec())?;
    Ok(())
}
