//! The rules of single values: finite, positive and non-negative numbers, vectors of the
//! case's dimension, each error naming its key.

use crate::base::error::{Error, Result};

pub fn finite(key: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::input(format!(
            "{key} = {v}: expected a finite number"
        )))
    }
}

pub fn positive(key: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::input(format!("{key} = {v}: expected a number > 0")))
    }
}

pub fn non_negative(key: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::input(format!("{key} = {v}: expected a number >= 0")))
    }
}

pub fn check_vector(v: &[f64], dim: usize, key: &str) -> Result<Vec<f64>> {
    if v.len() != dim {
        return Err(Error::input(format!(
            "{key} has {} components: expected {dim}, the dimension of the domain",
            v.len()
        )));
    }
    for (k, x) in v.iter().enumerate() {
        finite(&format!("{key}[{k}]"), *x)?;
    }
    Ok(v.to_vec())
}
