//! Range checks for settings, each error naming its key: used by the
//! learners' hyperparameter sections and the experiment's own settings.
//! Every check of a setting (`check` on each config struct) returns a
//! [`ConfigError`].

/// A setting refused: its key (dotted, as in the file: `ppo.num_steps`,
/// `env.reward.scale`) and the message a person reads, which names the key,
/// the value and what is accepted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ConfigError {
    pub key: String,
    pub message: String,
}

impl ConfigError {
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            message: message.into(),
        }
    }

    /// The same error one level down: `prefix` (`env.`, `training_`)
    /// joins the front of the key and of the message.
    pub fn prefixed(self, prefix: &str) -> Self {
        Self {
            key: format!("{prefix}{}", self.key),
            message: format!("{prefix}{}", self.message),
        }
    }

    /// The error of a check inside a file's section (`env`, `ftg`): the
    /// key becomes `SECTION.key`, the message `SECTION: message`.
    pub fn in_section(self, section: &str) -> Self {
        Self {
            key: format!("{section}.{}", self.key),
            message: format!("{section}: {}", self.message),
        }
    }

    /// Whether the message mentions `text` (what the tests ask of it).
    pub fn contains(&self, text: &str) -> bool {
        self.message.contains(text)
    }
}

pub fn at_least(key: &str, v: usize, min: usize) -> Result<(), ConfigError> {
    if v < min {
        return Err(ConfigError::new(
            key,
            format!("{key} must be >= {min}, got {v}"),
        ));
    }
    Ok(())
}

/// A finite value in [lo, hi] (inclusive).
pub fn within(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if !(v.is_finite() && v >= lo && v <= hi) {
        // The smallest positive f64 as a bound means "> 0".
        let interval = if lo == f64::MIN_POSITIVE {
            format!("(0, {}]", show(hi))
        } else {
            format!("[{}, {}]", show(lo), show(hi))
        };
        return Err(ConfigError::new(
            key,
            format!(
                "{key} must be a finite number in {interval}, got {}",
                show(v)
            ),
        ));
    }
    Ok(())
}

/// A number as a person reads it: plain between 1e-4 and 1e6, else in
/// exponent form (never the 310 digits of `{}` on 1e-308).
pub fn show(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// At most `max` characters of a value echoed in a message (a 200 kB name
/// is not repeated back in full).
pub fn shorten(text: &str, max: usize) -> String {
    if text.chars().count() <= max {
        return text.to_string();
    }
    let head: String = text.chars().take(max).collect();
    format!("{head}... ({} characters)", text.chars().count())
}

/// A positive value; infinity allowed where it means "no limit".
pub fn positive_or_inf(key: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_nan() || v <= 0.0 {
        return Err(ConfigError::new(
            key,
            format!("{key} must be > 0 (.inf for no limit), got {v}"),
        ));
    }
    Ok(())
}

/// Hidden layer sizes: at least one, each in 1..=4096.
pub fn hidden(key: &str, sizes: &[usize]) -> Result<(), ConfigError> {
    if sizes.is_empty() || sizes.iter().any(|&n| n == 0 || n > 4096) {
        return Err(ConfigError::new(
            key,
            format!("{key} must list 1 or more layer sizes in 1..=4096, got {sizes:?}"),
        ));
    }
    Ok(())
}
