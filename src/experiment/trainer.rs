//! One job (an algorithm on a seed), resumable: EEPPO and the PPO ablations
//! (sec. 1.6: ES phases over the trajectory space alternate with PPO
//! updates), and SAC with or without the FTG.
//!
//! Everything that happens at a boundary (ES phase, evaluation, checkpoint)
//! happens between learner iterations, in a fixed order; after every
//! checkpoint the environments restart from a seed derived from the job seed
//! and the checkpoint count. A run resumed from a checkpoint therefore
//! computes exactly what the uninterrupted run computes.

use super::error::{ExperimentError, Result};
use super::events::EventWriter;
use super::job_dir::{FinalRecord, FINAL, FINAL_TERMS, FOOTFALLS, TIMING};
use super::logs::write_logs;
use super::records::{EsRow, EvalRow, JobState, RefitRow, TrainRow};
use crate::rl::RlError;
use crate::robot::MOTORS;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use super::algorithm::Algorithm;
use super::config::ExperimentConfig;
use super::evaluation::{episodes_csv, es_start, evaluate_protocol, terms_csv, trajectory_csv};
use super::job_dir::Job;
use crate::env::rl_adapter::GaitVecEnv;
use crate::env::{EndReason, TrajectoryGenerator, OBS_DIM};
use crate::ftg::es::Es;
use crate::ftg::Ftg;
use crate::io::write_atomic;
use crate::rl::storage::ExternalEpisode;
use crate::rl::Learner;
use crate::robot::Quadruped;

/// Seed of the environments after checkpoint `boundary`.
fn boundary_seed(seed: u64, boundary: u64) -> u64 {
    crate::env::vec_env::env_seed(seed ^ 0xA5A5_5A5A_0F0F_F0F0, boundary as usize)
}

/// A live progress line (steps and recent return/speed).
pub trait Progress: Sync {
    fn update(&self, learner_steps: u64, message: String);
}

impl Progress for indicatif::ProgressBar {
    fn update(&self, learner_steps: u64, message: String) {
        self.set_position(learner_steps);
        self.set_message(message);
    }
}

/// The deterministic action of `learner` for an env observation.
pub fn act(learner: &dyn Learner, obs: &[f64; OBS_DIM]) -> Result<[f64; MOTORS], RlError> {
    let a = learner.act(&obs.map(|x| x as f32))?;
    Ok(std::array::from_fn(|j| a[j] as f64))
}

/// A sampled action (an on-policy learner's stochastic policy) from the
/// caller's stream.
fn sample(
    learner: &dyn Learner,
    obs: &[f64; OBS_DIM],
    rng: &mut rand_chacha::ChaCha8Rng,
) -> Result<[f64; MOTORS], RlError> {
    let a = learner.sample(&obs.map(|x| x as f32), rng)?;
    Ok(std::array::from_fn(|j| a[j] as f64))
}

/// An ES episode in the learner's terms (f32 rows).
fn external_episode(ep: &crate::ftg::es::EsEpisode) -> ExternalEpisode {
    let rows = |v: &[[f64; OBS_DIM]]| -> Vec<Vec<f32>> {
        v.iter()
            .map(|o| o.iter().map(|&x| x as f32).collect())
            .collect()
    };
    ExternalEpisode {
        obs: rows(&ep.obs),
        actions: ep
            .actions
            .iter()
            .map(|a| a.iter().map(|&x| x as f32).collect())
            .collect(),
        rewards: ep.rewards.iter().map(|&r| r as f32).collect(),
        terminated: ep.terminated,
        final_obs: ep.final_obs.iter().map(|&x| x as f32).collect(),
    }
}

/// A new learner for `algorithm`: its registered learner, built from the
/// experiment's section for it, for the job's budget
/// (`ExperimentConfig::total_steps_for`, the one place a budget comes
/// from: the runner's loop stops there, and PPO's learning-rate decay ends
/// there).
fn new_learner(
    cfg: &ExperimentConfig,
    algorithm: Algorithm,
    seed: u64,
) -> Result<Box<dyn Learner>> {
    let learner = algorithm.learner();
    let shape = cfg.learner_shape(algorithm, seed);
    Ok((learner.build)(cfg.learner_section(learner.kind), shape)?)
}

fn generator(ftg: &Option<Ftg>) -> Option<Arc<dyn TrajectoryGenerator>> {
    ftg.clone()
        .map(|f| Arc::new(f) as Arc<dyn TrajectoryGenerator>)
}

/// Runs (or resumes, or skips if finished) one job, its environments on
/// `threads` workers (the numbers are the same for any count); returns its
/// final record. The phases, in their fixed order: open the job directory,
/// start or resume, then per learner iteration collect (and log), ES,
/// evaluate, checkpoint; finally finish.
pub fn run_job(
    cfg: &ExperimentConfig,
    job: Job,
    threads: usize,
    restart: bool,
    progress: &dyn Progress,
) -> Result<FinalRecord> {
    let dir = job.dir(&cfg.experiment_dir());
    // One process per job; the lock goes when this function returns.
    let _lock = super::guard::lock(&dir)?;
    if let Some(done) = open(cfg, job, restart, &dir)? {
        return Ok(done);
    }
    let mut run = JobRun::start_or_resume(cfg, job, threads, dir)?;
    while run.learner.steps() < run.total_steps {
        run.collect(progress)?;
        run.es_phase()?;
        run.evaluate_phase()?;
        // Asked to stop: at the next scheduled checkpoint, so that the
        // resumed job's numbers are an uninterrupted one's.
        if run.checkpoint_phase()? && super::stop::stop_requested() {
            return Err(ExperimentError::Stopped(format!(
                "{} at {} learner steps",
                job.id(),
                run.learner.steps()
            )));
        }
    }
    let record = run.finish()?;
    super::archive::store(cfg, job, restart)?;
    Ok(record)
}

/// Opens the (locked) job directory: clears it for `--restart`, repairs an
/// interrupted checkpoint write, restores the job from the archive, checks
/// the settings it ran with. Returns the final record of a finished job.
fn open(
    cfg: &ExperimentConfig,
    job: Job,
    restart: bool,
    dir: &Path,
) -> Result<Option<FinalRecord>> {
    if restart {
        clear_job_dir(dir)?;
    }
    recover_job_dir(dir)?;
    let final_path = dir.join(FINAL);
    if !restart && !final_path.exists() {
        super::archive::restore(cfg, job)?;
    }
    // Resumed, restored or finished: only under the settings it ran with.
    super::guard::check_config(cfg, job, dir)?;
    if !final_path.exists() {
        return Ok(None);
    }
    super::archive::store(cfg, job, false)?;
    let text =
        std::fs::read_to_string(&final_path).map_err(|e| ExperimentError::at(&final_path, e))?;
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| ExperimentError::at(&final_path, e))
}

/// A job in progress: what it trains, on what, and where it writes.
struct JobRun<'a> {
    cfg: &'a ExperimentConfig,
    job: Job,
    threads: usize,
    dir: PathBuf,
    total_steps: u64,
    robot: Arc<Quadruped>,
    env: GaitVecEnv,
    learner: Box<dyn Learner>,
    state: JobState,
    /// The FTG the ES perturbs (the config's, refitted each phase).
    base_ftg: Option<Ftg>,
    started: Instant,
    timing: String,
    log_every: u64,
    next_log: u64,
    /// The live metrics (TensorBoard's format).
    events: EventWriter,
    /// What the learner measured at its last update.
    metrics: crate::rl::learner::Metrics,
    /// Learner steps and time at the last log point (steps per second).
    last_log: (u64, Instant),
}

impl<'a> JobRun<'a> {
    /// A fresh learner and state, or the checkpoint's.
    fn start_or_resume(
        cfg: &'a ExperimentConfig,
        job: Job,
        threads: usize,
        dir: PathBuf,
    ) -> Result<Self> {
        std::fs::create_dir_all(&dir).map_err(|e| ExperimentError::at(&dir, e))?;
        let ckpt = checkpoint_dir(&dir);
        let robot = Arc::new(Quadruped::load(&cfg.env.sim)?);
        let mut env = GaitVecEnv::new(cfg.env.clone(), cfg.num_envs, threads)?;
        let algorithm = job.algorithm;
        let total_steps = cfg.total_steps_for(algorithm);
        let (mut learner, state) = if ckpt.exists() {
            resume(&ckpt, cfg, job)?
        } else {
            start(cfg, job)?
        };
        env.set_generator(generator(&state.ftg));
        learner.begin(&mut env, boundary_seed(job.seed, state.boundary))?;
        let base_ftg = if algorithm.uses_ftg() {
            Some(Ftg::fit(cfg.ftg.clone())?)
        } else {
            None
        };
        let timing = std::fs::read_to_string(dir.join(TIMING))
            .unwrap_or_else(|_| "learner_steps,es_steps,wall_seconds_this_session\n".into());
        let log_every = (cfg.eval_every / 4).max(1);
        let next_log = learner.steps() + log_every;
        let events = EventWriter::open(&dir, state.events_bytes)?;
        let last_log = (learner.steps(), Instant::now());
        Ok(Self {
            cfg,
            job,
            threads,
            dir,
            total_steps,
            robot,
            env,
            learner,
            state,
            base_ftg,
            started: Instant::now(),
            timing,
            log_every,
            next_log,
            events,
            metrics: Vec::new(),
            last_log,
        })
    }

    fn evaluate_now(&self) -> Result<super::evaluation::Evaluation> {
        let learner = self.learner.as_ref();
        evaluate_protocol(
            &self.cfg.evaluation,
            &self.cfg.env,
            &self.robot,
            generator(&self.state.ftg),
            &|o| Ok(act(learner, o)?),
            self.threads,
        )
    }

    /// Collect: one learner iteration (rollout and update); a log row of
    /// the training episodes at each log point and at every checkpoint, so
    /// that no finished episode is pending across a boundary (a resumed run
    /// would not see it).
    fn collect(&mut self, progress: &dyn Progress) -> Result<()> {
        self.metrics = self.learner.advance(&mut self.env)?;
        let steps = self.learner.steps();
        let state = &mut self.state;
        if steps >= self.next_log || steps >= self.total_steps || steps >= state.next_checkpoint {
            self.next_log = steps + self.log_every;
            let eps: Vec<_> = self.env.finished.drain(..).collect();
            let n = eps.len().max(1) as f64;
            let row = TrainRow {
                learner_steps: steps,
                es_steps: state.es_steps,
                episodes: eps.len(),
                mean_return: eps.iter().map(|e| e.episode_return).sum::<f64>() / n,
                mean_speed: eps.iter().map(|e| e.mean_speed).sum::<f64>() / n,
                falls: eps.iter().filter(|e| e.fell).count(),
                ends: EndReason::ALL
                    .iter()
                    .map(|r| {
                        let n = eps.iter().filter(|e| e.end == *r).count();
                        (r.name().to_string(), n)
                    })
                    .collect(),
            };
            // What the last held-out evaluation said, and the ES's steps for
            // a job that has an ES.
            let held_out = state.eval_rows.last().map_or(String::new(), |r| {
                let trot = r
                    .held_out
                    .trot_success_rate
                    .map_or(String::new(), |t| format!(", trot {t:.2}"));
                format!("  held-out success {:.2}{trot}", r.held_out.success_rate)
            });
            let es = if state.es.is_some() {
                format!("  ES steps {}", state.es_steps)
            } else {
                String::new()
            };
            progress.update(
                steps,
                format!(
                    "return {:8.1}  speed {:5.2} m/s{es}{held_out}",
                    row.mean_return, row.mean_speed
                ),
            );
            let (then, at) = self.last_log;
            let rate = (steps - then) as f64 / at.elapsed().as_secs_f64().max(1e-9);
            self.last_log = (steps, Instant::now());
            let mut scalars: Vec<(&str, f64)> = self.metrics.clone();
            scalars.extend([
                ("train/episode_return", row.mean_return),
                ("train/episode_speed", row.mean_speed),
                ("train/episodes", row.episodes as f64),
                ("train/falls", row.falls as f64),
                ("time/steps_per_second", rate),
            ]);
            if state.es.is_some() {
                scalars.push(("es/steps", state.es_steps as f64));
            }
            self.events.scalars(steps, &scalars)?;
            state.train_rows.push(row);
        }
        Ok(())
    }

    /// ES: when due, the current policy scores each sampled trajectory.
    fn es_phase(&mut self) -> Result<()> {
        let steps = self.learner.steps();
        let (cfg, job, algorithm) = (self.cfg, self.job, self.job.algorithm);
        let state = &mut self.state;
        let (Some(es), Some(base)) = (state.es.as_mut(), self.base_ftg.as_ref()) else {
            return Ok(());
        };
        if steps < state.next_es {
            return Ok(());
        }
        state.next_es += cfg.es_schedule.every_steps;
        let last_success = state.eval_rows.last().map(|r| r.held_out.success_rate);
        if !cfg
            .es_schedule
            .allows_phase_at(steps, self.total_steps, last_success)
        {
            return Ok(());
        }
        let reuse = algorithm.reuses_es_experience();
        let mut winner = None;
        {
            let l: &dyn Learner = self.learner.as_ref();
            // EEPPO scores with the deterministic policy; eeppo_reuse
            // with the stochastic one, whose episodes PPO can learn from.
            let policy = move |obs: &[f64; OBS_DIM], rng: &mut rand_chacha::ChaCha8Rng| {
                let action = if reuse {
                    sample(l, obs, rng)
                } else {
                    act(l, obs)
                };
                action.map_err(|e| Box::new(e) as crate::ftg::PolicyError)
            };
            // The job's threads score the candidates (the same numbers for
            // any count).
            es.config.threads = self.threads;
            for _ in 0..cfg.es_schedule.iterations {
                let starts = es_starts(cfg, job, es);
                let (ftg, it, episode) =
                    es.iterate(base, &cfg.env, &self.robot, &policy, &starts)?;
                state.es_steps += it.env_steps as u64;
                state.es_rows.push(EsRow::of(steps, &it, &es.theta));
                // The placebo (`es_schedule.apply: false`) keeps the prior.
                if cfg.es_schedule.apply {
                    state.ftg = Some(ftg);
                }
                winner = episode;
            }
        }
        self.env.set_generator(generator(&state.ftg));
        self.es_scalars(steps)?;
        self.refit_critic(steps)?;
        // The last iteration's winner rolled the FTG PPO continues with
        // (its values from the critic PPO resumes with).
        if reuse {
            if let Some(ep) = &winner {
                self.learner.add_external_episode(&external_episode(ep))?;
                self.state.es_steps_reused += ep.rewards.len() as u64;
            }
        }
        Ok(())
    }

    /// The ES phase just run at `steps`, for TensorBoard: its last
    /// iteration's scores, step size and key-point offset, and how many of
    /// its iterations adopted a sample (es.csv has every iteration).
    fn es_scalars(&mut self, steps: u64) -> Result<()> {
        let rows = &self.state.es_rows;
        let phase: Vec<&EsRow> = rows.iter().filter(|r| r.learner_steps == steps).collect();
        let Some(last) = phase.last() else {
            return Ok(());
        };
        let adopted = phase.iter().filter(|r| r.adopted).count();
        self.events.scalars(
            steps,
            &[
                ("es/current_return", last.current),
                ("es/best_sample_return", last.best_sample),
                ("es/mean_sample_return", last.mean_sample),
                ("es/sigma", last.sigma),
                ("es/max_offset", last.max_offset),
                ("es/adopted_iterations", adopted as f64),
            ],
        )
    }

    /// After an ES phase at `steps`, the remedy for a critic left with the
    /// old generator's values (`es_schedule.refit_critic`): refit it under
    /// the new one before PPO resumes. Its episodes are not training's:
    /// train.csv does not count them.
    fn refit_critic(&mut self, steps: u64) -> Result<()> {
        let rollouts = self.cfg.es_schedule.refit_critic;
        if rollouts == 0 {
            return Ok(());
        }
        // PPO's value loss over its last update, the one just before this
        // phase (the job's loop runs an update before every phase).
        let before = self
            .metrics
            .iter()
            .find(|(tag, _)| *tag == "ppo/value_loss")
            .map(|(_, v)| *v);
        let finished = self.env.finished.len();
        let r = self.learner.refit_critic(&mut self.env, rollouts)?;
        self.env.finished.truncate(finished);
        self.events.scalars(
            steps,
            &[
                ("refit/first_value_loss", r.first_value_loss),
                ("refit/last_value_loss", r.last_value_loss),
                ("refit/first_rollout_value_loss", r.first_rollout_value_loss),
            ],
        )?;
        self.state.refit_rows.push(RefitRow {
            learner_steps: steps,
            env_steps: r.env_steps,
            first_value_loss: r.first_value_loss,
            last_value_loss: r.last_value_loss,
            ppo_value_loss_before: before,
            first_rollout_value_loss: Some(r.first_rollout_value_loss),
        });
        Ok(())
    }

    /// Evaluate: when due, the held-out protocol.
    fn evaluate_phase(&mut self) -> Result<()> {
        let steps = self.learner.steps();
        if steps < self.state.next_eval {
            return Ok(());
        }
        self.state.next_eval += self.cfg.eval_every;
        let e = self.evaluate_now()?;
        let h = &e.summary;
        let mut scalars = vec![
            ("eval/held_out_success", h.success_rate),
            ("eval/held_out_return", h.mean_return),
            ("eval/held_out_speed", h.mean_speed),
        ];
        if let Some(t) = h.trot_success_rate {
            scalars.push(("eval/held_out_trot_success", t));
        }
        self.events.scalars(steps, &scalars)?;
        self.state.eval_rows.push(EvalRow {
            learner_steps: steps,
            es_steps: self.state.es_steps,
            held_out: e.summary,
            episodes: e.episodes,
            summary: e.nominal.map(|n| n.0).unwrap_or_default(),
        });
        Ok(())
    }

    /// Checkpoint: when due (and not at the end), the learner and the job
    /// state, the logs, the timing; then the environments restart from the
    /// boundary's seed.
    fn checkpoint_phase(&mut self) -> Result<bool> {
        let steps = self.learner.steps();
        if steps < self.state.next_checkpoint || steps >= self.total_steps {
            return Ok(false);
        }
        self.state.next_checkpoint += self.cfg.checkpoint_every;
        self.state.boundary += 1;
        self.state.events_bytes = self.events.len();
        self.learner.save(
            &checkpoint_dir(&self.dir),
            serde_json::to_value(&self.state).map_err(ExperimentError::internal)?,
        )?;
        write_logs(&self.dir, &self.state, self.cfg.evaluation.min_speed)?;
        self.record_time()?;
        self.learner.begin(
            &mut self.env,
            boundary_seed(self.job.seed, self.state.boundary),
        )?;
        Ok(true)
    }

    fn record_time(&mut self) -> Result<()> {
        self.timing.push_str(&format!(
            "{},{},{:.1}\n",
            self.learner.steps(),
            self.state.es_steps,
            self.started.elapsed().as_secs_f64()
        ));
        write_atomic(&self.dir.join(TIMING), self.timing.as_bytes())
            .map_err(|e| ExperimentError::at(&self.dir.join(TIMING), e))
    }

    /// Finish: the final evaluation, its per-episode, per-term and
    /// step-by-step records, the FTG, the compact policy, and the done
    /// marker last; the checkpoint goes.
    fn finish(mut self) -> Result<FinalRecord> {
        let (cfg, dir) = (self.cfg, self.dir.clone());
        let e = self.evaluate_now()?;
        write_logs(&dir, &self.state, cfg.evaluation.min_speed)?;
        write_atomic(
            &dir.join(crate::experiment::job_dir::FINAL_EPISODES),
            episodes_csv(&e.episodes, cfg.evaluation.min_speed).as_bytes(),
        )
        .map_err(|err| {
            ExperimentError::at(&dir.join(crate::experiment::job_dir::FINAL_EPISODES), err)
        })?;
        write_atomic(&dir.join(FINAL_TERMS), terms_csv(&e.episodes).as_bytes())
            .map_err(|err| ExperimentError::at(&dir.join(FINAL_TERMS), err))?;
        write_atomic(&dir.join(FOOTFALLS), e.footfalls_csv().as_bytes())
            .map_err(|err| ExperimentError::at(&dir.join(FOOTFALLS), err))?;
        let (summary, trajectory) = e.nominal.unwrap_or_default();
        write_atomic(
            &dir.join(crate::experiment::job_dir::FINAL_TRAJECTORY),
            trajectory_csv(&trajectory).as_bytes(),
        )
        .map_err(|e| {
            ExperimentError::at(&dir.join(crate::experiment::job_dir::FINAL_TRAJECTORY), e)
        })?;
        if let Some(ftg) = &self.state.ftg {
            write_atomic(&dir.join("ftg.yaml"), ftg.to_yaml()?.as_bytes())
                .map_err(|e| ExperimentError::at(&dir.join("ftg.yaml"), e))?;
        }
        self.learner.save_policy(
            &dir.join(super::job_dir::POLICY),
            serde_json::to_value(self.state.compact()).map_err(ExperimentError::internal)?,
        )?;
        self.record_time()?;
        let record = FinalRecord {
            algorithm: self.job.algorithm.name().into(),
            seed: self.job.seed,
            learner_steps: self.learner.steps(),
            es_steps: self.state.es_steps,
            es_steps_reused: self.state.es_steps_reused,
            critic_refit_steps: self.state.refit_rows.iter().map(|r| r.env_steps).sum(),
            held_out: e.summary,
            evaluation: summary,
            provenance: Some(crate::provenance::Provenance::current(self.threads)),
        };
        let json = serde_json::to_string_pretty(&record).map_err(ExperimentError::internal)?;
        write_atomic(&dir.join(FINAL), json.as_bytes())
            .map_err(|e| ExperimentError::at(&dir.join(FINAL), e))?;
        let _ = std::fs::remove_dir_all(checkpoint_dir(&dir));
        Ok(record)
    }
}

/// A fresh learner and job state.
fn start(cfg: &ExperimentConfig, job: Job) -> Result<(Box<dyn Learner>, JobState)> {
    let algorithm = job.algorithm;
    let learner = new_learner(cfg, algorithm, job.seed)?;
    let ftg = if algorithm.uses_ftg() {
        Some(Ftg::fit(cfg.ftg.clone())?)
    } else {
        None
    };
    let es = if algorithm.uses_es() {
        Some(Es::new(cfg.es.clone(), cfg.ftg.key_points.len(), job.seed))
    } else {
        None
    };
    let state = JobState {
        boundary: 0,
        es_steps: 0,
        es_steps_reused: 0,
        next_eval: cfg.eval_every,
        next_es: cfg.es_schedule.start_steps.max(cfg.es_schedule.every_steps),
        next_checkpoint: cfg.checkpoint_every,
        ftg,
        es,
        eval_rows: Vec::new(),
        train_rows: Vec::new(),
        es_rows: Vec::new(),
        events_bytes: 0,
        refit_rows: Vec::new(),
    };
    Ok((learner, state))
}

/// The learner and job state of a checkpoint, which must be a full one of
/// the job's kind.
fn resume(ckpt: &Path, cfg: &ExperimentConfig, job: Job) -> Result<(Box<dyn Learner>, JobState)> {
    let (learner, extra) = crate::rl::learner::load(ckpt, cfg.num_envs)?;
    let wanted = job.algorithm.learner().kind;
    if learner.kind() != wanted || crate::rl::checkpoint::saved_policy_only(ckpt)? {
        return Err(ExperimentError::Invalid(format!(
            "checkpoint {}: a {} checkpoint{}, but {} resumes from a full {wanted} one",
            ckpt.display(),
            learner.kind(),
            if learner.kind() == wanted {
                " without its training state"
            } else {
                ""
            },
            job.id()
        )));
    }
    let state: JobState = serde_json::from_value(extra)
        .map_err(|e| ExperimentError::file("checkpoint", ckpt, format!("job state: {e}")))?;
    Ok((learner, state))
}

/// Empties a job directory but for its lock (`--restart`).
fn clear_job_dir(dir: &Path) -> Result<()> {
    for entry in std::fs::read_dir(dir).map_err(|e| ExperimentError::at(dir, e))? {
        let path = entry.map_err(|e| ExperimentError::at(dir, e))?.path();
        if path.file_name().is_some_and(|n| n == ".lock") {
            continue;
        }
        let removed = if path.is_dir() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
        removed.map_err(|e| ExperimentError::at(&path, e))?;
    }
    Ok(())
}

/// What a killed run left in a job directory: a checkpoint caught between
/// its two renames is put back in place (the newest complete copy), and
/// the temporaries of unfinished writes are removed. Runs under the job's
/// lock, so no live writer owns them.
pub(crate) fn recover_job_dir(dir: &Path) -> Result<()> {
    if !dir.is_dir() {
        return Ok(());
    }
    for ckpt in [checkpoint_dir(dir), dir.join(super::job_dir::POLICY)] {
        if let Some(from) = crate::rl::checkpoint::recover(&ckpt)? {
            // On stderr, beside the progress bars: a user should know.
            eprintln!(
                "{}: recovered from {} (a run was stopped while replacing it)",
                ckpt.display(),
                from.display()
            );
        }
    }
    crate::io::remove_stale_temporaries(dir).map_err(|e| ExperimentError::at(dir, e))?;
    Ok(())
}

/// Where a job keeps its resumable state.
pub fn checkpoint_dir(job_dir: &Path) -> PathBuf {
    job_dir.join(crate::experiment::job_dir::CHECKPOINT)
}

/// The starts of the ES's next iteration: its own stream, never the
/// held-out ones (the first as with a single start, the others on indices
/// no iteration reaches).
fn es_starts(cfg: &ExperimentConfig, job: Job, es: &Es) -> Vec<crate::env::Start> {
    (0..es.config.starts.max(1) as u64)
        .map(|j| {
            let index = es.iteration as u64 + (j << 40);
            es_start(&cfg.evaluation.start, job.seed, index)
        })
        .collect()
}
