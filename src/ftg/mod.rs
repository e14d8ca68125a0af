//! The foot trajectory generator (paper sec. 1.4, eq. 9-12): a CPG drives an
//! RBF layer whose linear read-out is a foot-position offset; a diagonal trot
//! (FR and RL at phase t, FL and RR half a period later) through the robot's leg
//! inverse kinematics gives the 12-D joint-offset signal.

pub mod error;
pub mod es;
pub mod run;

pub use error::{FtgError, PolicyError};

use crate::check::ConfigError;
use crate::robot::MOTORS;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::env::TrajectoryGenerator;
use crate::robot::Quadruped;

/// The oscillator of eq. 9.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Oscillator {
    /// o0 = A sin(wt), o1 = A sin(wt + B) (the paper, ETG-RL).
    Sine,
    /// Thor et al.'s SO(2) oscillator o(k+1) = tanh(W o(k)), alpha 1.01,
    /// phi 0.02 pi per control step; its period replaces `period`.
    So2,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CentreSpacing {
    Even,
    Etg,
}

/// How W is fitted to the key points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FitMethod {
    /// Closed-form ridge least squares, b the mean of the points being fitted.
    Ridge,
    /// ETG-RL train.py's Opt_with_points / LS_sol: gradient descent (step
    /// 0.05) on |A w - p|^2 until it is <= 1e-4 or 1000 iterations; b stays
    /// the prior key points' mean; a moved set of points (the ES) starts from
    /// the prior's weights and is pulled back to them (lambda 0.5).
    EtgDescent,
}

/// The generator's shape. Defaults: ETG-RL's (A 0.2, B pi/2, T 0.5 s, H 20,
/// sigma^2 0.04) and its prior key points (S 0.05, F 0.1, P 0.01).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FtgConfig {
    pub oscillator: Oscillator,
    /// CPG amplitude A.
    pub amplitude: f64,
    /// Phase shift B between the two CPG outputs, rad.
    pub phase_shift: f64,
    /// Phase of the first CPG output at t = 0, rad: o0 = A sin(wt + phi),
    /// o1 = A sin(wt + phi + B). The paper's eq. 9: 0; ETG-RL's ETG_layer:
    /// -pi/2 (its phases are [-pi/2, 0]).
    pub phase_offset: f64,
    /// CPG period T, s.
    pub period: f64,
    /// RBF kernels H.
    pub kernels: usize,
    /// RBF width sigma^2.
    pub sigma_sq: f64,
    /// Centre spacing: `even` puts the H centres at t = h T / H (the paper:
    /// evenly spaced phases of one period); `etg` at t = h T / (H - 0.9), as
    /// ETG-RL's ETG_layer does (the last centres wrap past one period).
    pub centres: CentreSpacing,
    /// Key points (x, z) of the foot offset, m, at `key_times`, s.
    pub key_points: Vec<[f64; 2]>,
    pub key_times: Vec<f64>,
    /// How W is fitted (`ridge`; ETG-RL's `etg_descent`).
    pub fit: FitMethod,
    /// Ridge of the key-point fit.
    pub ridge: f64,
    /// Nominal foot positions (FR, FL, RR, RL) relative to the base's centre
    /// of mass, m, as ETG-RL gives them (motion_imitation's foot "local"
    /// positions are taken from the COM: its HIP_OFFSETS include COM_OFFSET).
    /// An experiment file that leaves it out gets its robot spec's.
    pub nominal_feet: [[f64; 3]; 4],
    /// The base COM in the URDF base frame, m (the base link's inertial
    /// origin), which turns `nominal_feet` into URDF-frame targets. An
    /// experiment file that leaves it out gets its robot URDF's.
    pub com_offset: [f64; 3],
    /// Control step at which the SO(2) oscillator advances, s.
    pub control_dt: f64,
}

/// ETG-RL's prior swing/stance curve: step S, foot height F, penetration P.
pub fn prior_key_points(s: f64, f: f64, p: f64) -> Vec<[f64; 2]> {
    vec![
        [0.0, -p],
        [-s, -p / 2.0],
        [-1.5 * s, 0.6 * f],
        [0.0, f],
        [1.5 * s, 0.6 * f],
        [s, -p / 2.0],
    ]
}

impl Default for FtgConfig {
    fn default() -> Self {
        let period = 0.5;
        Self {
            oscillator: Oscillator::Sine,
            amplitude: 0.2,
            phase_shift: std::f64::consts::FRAC_PI_2,
            phase_offset: 0.0,
            period,
            kernels: 20,
            sigma_sq: 0.04,
            centres: CentreSpacing::Even,
            key_points: prior_key_points(0.05, 0.1, 0.01),
            key_times: vec![0.5 * period + 0.1, 0.0, 0.05, 0.1, 0.15, 0.2],
            fit: FitMethod::Ridge,
            ridge: 1e-10,
            // The A1's (`assets/a1/robot.yaml` and the URDF's trunk inertial
            // origin; a test keeps them equal).
            nominal_feet: [
                [0.18, -0.15, -0.23],
                [0.18, 0.148, -0.23],
                [-0.18, -0.14, -0.23],
                [-0.18, 0.135, -0.23],
            ],
            com_offset: [0.012731, 0.002186, 0.000515],
            control_dt: 0.026,
        }
    }
}

impl FtgConfig {
    pub fn check(&self) -> Result<(), ConfigError> {
        if self.kernels == 0 {
            return Err(ConfigError::new("ftg.kernels", "ftg.kernels must be >= 1"));
        }
        if self.key_points.len() != self.key_times.len() || self.key_points.is_empty() {
            return Err(ConfigError::new(
                "ftg",
                format!(
                    "ftg: {} key points but {} key times",
                    self.key_points.len(),
                    self.key_times.len()
                ),
            ));
        }
        for (name, v) in [
            ("period", self.period),
            ("sigma_sq", self.sigma_sq),
            ("amplitude", self.amplitude),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ConfigError::new(
                    format!("ftg.{name}"),
                    format!("ftg.{name} must be > 0, got {v}"),
                ));
            }
        }
        Ok(())
    }

    /// The CPG output at time t (eq. 9).
    pub fn cpg(&self, t: f64) -> [f64; 2] {
        match self.oscillator {
            Oscillator::Sine => {
                let w = std::f64::consts::TAU / self.period;
                let (p0, p1) = (self.phase_offset, self.phase_offset + self.phase_shift);
                [
                    self.amplitude * (p0 + w * t).sin(),
                    self.amplitude * (p1 + w * t).sin(),
                ]
            }
            Oscillator::So2 => {
                // Iterate the SO(2) map from its start state; one step per control step.
                let (alpha, phi) = (1.01, 0.02 * std::f64::consts::PI);
                let w = [
                    [alpha * phi.cos(), alpha * phi.sin()],
                    [-alpha * phi.sin(), alpha * phi.cos()],
                ];
                let mut o = [0.0, 0.2];
                for _ in 0..(t / self.control_dt).round() as usize {
                    o = [
                        (w[0][0] * o[0] + w[0][1] * o[1]).tanh(),
                        (w[1][0] * o[0] + w[1][1] * o[1]).tanh(),
                    ];
                }
                o
            }
        }
    }

    /// RBF centres: the CPG at H evenly spaced phases of one period (eq. 10).
    pub fn centres(&self) -> Vec<[f64; 2]> {
        let denominator = match self.centres {
            CentreSpacing::Even => self.kernels as f64,
            CentreSpacing::Etg => self.kernels as f64 - 0.9,
        };
        (0..self.kernels)
            .map(|h| self.cpg(h as f64 * self.period / denominator))
            .collect()
    }

    /// The RBF activations at time t (eq. 11).
    pub fn features(&self, centres: &[[f64; 2]], t: f64) -> DVector<f64> {
        let o = self.cpg(t);
        DVector::from_iterator(
            centres.len(),
            centres
                .iter()
                .map(|c| (-((o[0] - c[0]).powi(2) + (o[1] - c[1]).powi(2)) / self.sigma_sq).exp()),
        )
    }
}

/// A fitted generator: P(t) = W V(t) + b (eq. 12), W 2 x H for (x, z).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ftg {
    pub config: FtgConfig,
    /// Rows: x and z; columns: kernels.
    pub weights: Vec<Vec<f64>>,
    pub bias: [f64; 2],
    #[serde(skip)]
    centres: Vec<[f64; 2]>,
}

/// Joint offsets, the URDF-frame foot targets, and whether the IK had to
/// clamp a target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FtgOutput {
    pub joint_offsets: [f64; MOTORS],
    pub foot_targets: [[f64; 3]; 4],
    pub clamped: bool,
}

/// ETG-RL train.py's LS_sol: gradient descent with step 0.05 on
/// |A x - b|^2 (+ 0.5 |x - w0|^2 pulled toward `w0` when given, starting
/// there), until the squared error is <= 1e-4 or after 1000 iterations.
fn etg_descent(a: &DMatrix<f64>, b: &DVector<f64>, w0: Option<&DVector<f64>>) -> DVector<f64> {
    let (alpha, lambda, precision) = (0.05, 0.5, 1e-4);
    let ata = a.transpose() * a;
    let atb = a.transpose() * b;
    let mut x = w0.cloned().unwrap_or_else(|| DVector::zeros(a.ncols()));
    let squared_error = |x: &DVector<f64>| (a * x - b).norm_squared();
    let mut i = 0;
    while squared_error(&x) > precision && i < 1000 {
        let mut dx = &ata * &x - &atb;
        if let Some(w0) = w0 {
            dx += (&x - w0) * lambda;
        }
        x -= dx * alpha;
        i += 1;
    }
    x
}

impl Ftg {
    /// Fits W and b to the config's key points (`FtgConfig::fit`).
    pub fn fit(config: FtgConfig) -> Result<Self, FtgError> {
        let points = config.key_points.clone();
        Self::fit_points(config, &points)
    }

    /// Fits to given key points (the ES moves them).
    pub fn fit_points(config: FtgConfig, points: &[[f64; 2]]) -> Result<Self, FtgError> {
        config.check()?;
        if points.len() != config.key_times.len() {
            return Err(FtgError::Fit(format!(
                "{} key points for {} key times",
                points.len(),
                config.key_times.len()
            )));
        }
        let centres = config.centres();
        let k = points.len();
        let h = config.kernels;
        let mut a = DMatrix::zeros(k, h);
        for (i, &t) in config.key_times.iter().enumerate() {
            a.set_row(i, &config.features(&centres, t).transpose());
        }
        let mean =
            |pts: &[[f64; 2]]| [0, 1].map(|c| pts.iter().map(|p| p[c]).sum::<f64>() / k as f64);
        let (bias, weights) = match config.fit {
            FitMethod::Ridge => {
                let bias = mean(points);
                // Dual form, well posed for H > K: W^T = A^T (A A^T + lambda I)^-1 (P - b).
                let gram = &a * a.transpose() + DMatrix::identity(k, k) * config.ridge;
                let chol = gram.cholesky().ok_or_else(|| {
                    FtgError::Fit("key-point fit: the RBF Gram matrix is singular".into())
                })?;
                let mut weights = Vec::new();
                for c in 0..2 {
                    let target = DVector::from_iterator(k, points.iter().map(|p| p[c] - bias[c]));
                    let w = a.transpose() * chol.solve(&target);
                    weights.push(w.iter().copied().collect());
                }
                (bias, weights)
            }
            FitMethod::EtgDescent => {
                let bias = mean(&config.key_points);
                let target = |pts: &[[f64; 2]], c: usize| {
                    DVector::from_iterator(k, pts.iter().map(|p| p[c] - bias[c]))
                };
                let mut weights: Vec<Vec<f64>> = Vec::new();
                for c in 0..2 {
                    let prior = etg_descent(&a, &target(&config.key_points, c), None);
                    let w = if points == config.key_points.as_slice() {
                        prior
                    } else {
                        etg_descent(&a, &target(points, c), Some(&prior))
                    };
                    weights.push(w.iter().copied().collect());
                }
                (bias, weights)
            }
        };
        Ok(Self {
            config,
            weights,
            bias,
            centres,
        })
    }

    fn ensure_centres(&mut self) {
        if self.centres.len() != self.config.kernels {
            self.centres = self.config.centres();
        }
    }

    /// Reloads centres after deserialisation.
    pub fn prepared(mut self) -> Self {
        self.ensure_centres();
        self
    }

    /// The (x, z) foot offset at CPG time t.
    pub fn offset(&self, t: f64) -> [f64; 2] {
        let centres = if self.centres.is_empty() {
            self.config.centres()
        } else {
            self.centres.clone()
        };
        let v = self.config.features(&centres, t);
        [0, 1].map(|c| {
            self.weights[c]
                .iter()
                .zip(v.iter())
                .map(|(w, x)| w * x)
                .sum::<f64>()
                + self.bias[c]
        })
    }

    /// Foot targets and joint offsets from `robot`'s standing pose at time
    /// t since reset: FR and RL at phase t, FL and RR at t + T/2 (a diagonal
    /// trot).
    pub fn output(&self, t: f64, robot: &Quadruped) -> FtgOutput {
        let half = 0.5 * self.config.period;
        let phase = [t, t + half, t + half, t];
        let mut out = FtgOutput {
            joint_offsets: [0.0; 12],
            foot_targets: [[0.0; 3]; 4],
            clamped: false,
        };
        for (leg, &phase) in phase.iter().enumerate() {
            let [dx, dz] = self.offset(phase);
            let n = self.config.nominal_feet[leg];
            let c = self.config.com_offset;
            let target = [n[0] + c[0] + dx, n[1] + c[1], n[2] + c[2] + dz];
            let ik = robot.legs[leg].inverse(target);
            out.clamped |= ik.clamped;
            out.foot_targets[leg] = target;
            for j in 0..3 {
                out.joint_offsets[3 * leg + j] = ik.q[j] - robot.default_pose()[3 * leg + j];
            }
        }
        out
    }

    pub fn to_yaml(&self) -> Result<String, FtgError> {
        serde_yaml_ng::to_string(self)
            .map_err(|e| FtgError::Fit(format!("the generator as YAML: {e}")))
    }

    pub fn from_yaml(text: &str, path: &std::path::Path) -> Result<Self, FtgError> {
        let file = |detail: String| FtgError::File {
            path: path.to_path_buf(),
            detail,
        };
        let ftg: Ftg = serde_yaml_ng::from_str(text).map_err(|e| file(e.to_string()))?;
        ftg.config.check().map_err(|e| file(e.to_string()))?;
        if ftg.weights.len() != 2 || ftg.weights.iter().any(|w| w.len() != ftg.config.kernels) {
            return Err(file(format!(
                "weights must be 2 x {} (kernels)",
                ftg.config.kernels
            )));
        }
        Ok(ftg.prepared())
    }
}

impl TrajectoryGenerator for Ftg {
    fn joint_offsets(&self, t: f64, robot: &Quadruped) -> [f64; MOTORS] {
        self.output(t, robot).joint_offsets
    }
}
