//! Range checks for settings, each error naming its key: used by the
//! learners' hyperparameter sections and the experiment's own settings.

pub fn at_least(key: &str, v: usize, min: usize) -> Result<(), String> {
    if v < min {
        return Err(format!("{key} must be >= {min}, got {v}"));
    }
    Ok(())
}

/// A finite value in [lo, hi] (inclusive).
pub fn within(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), String> {
    if !(v.is_finite() && v >= lo && v <= hi) {
        return Err(format!(
            "{key} must be a finite number in [{lo}, {hi}], got {v}"
        ));
    }
    Ok(())
}

/// A positive value; infinity allowed where it means "no limit".
pub fn positive_or_inf(key: &str, v: f64) -> Result<(), String> {
    if v.is_nan() || v <= 0.0 {
        return Err(format!("{key} must be > 0 (.inf for no limit), got {v}"));
    }
    Ok(())
}

/// Hidden layer sizes: at least one, each in 1..=4096.
pub fn hidden(key: &str, sizes: &[usize]) -> Result<(), String> {
    if sizes.is_empty() || sizes.iter().any(|&n| n == 0 || n > 4096) {
        return Err(format!(
            "{key} must list 1 or more layer sizes in 1..=4096, got {sizes:?}"
        ));
    }
    Ok(())
}
