//! Named f32 arrays: how the learners' weights, optimiser moments and
//! target networks reach a checkpoint's `weights.safetensors`, written and
//! read with the `safetensors` crate (the format's reference
//! implementation, which candle and PyTorch's loader also use; candle is a
//! test dependency only, the autograd the backward passes are checked
//! against).

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::Path;

use safetensors::{Dtype, SafeTensors, View};

/// One array: row-major f32 values and their shape.
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    pub shape: Vec<usize>,
    pub data: Vec<f32>,
}

/// A checkpoint's arrays by name.
pub type Tensors = HashMap<String, Array>;

/// Why a safetensors file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum TensorsError {
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error("not a safetensors file: {0}")]
    Format(#[from] safetensors::SafeTensorError),
    #[error("tensor '{name}' holds {dtype}, gaitlab's tensors are F32")]
    NotF32 { name: String, dtype: String },
}

impl Array {
    /// `data` laid out as `shape`; panics when their sizes differ (a
    /// programming error: every caller slices a buffer by its own shape).
    pub fn new(shape: &[usize], data: &[f32]) -> Self {
        assert_eq!(
            shape.iter().product::<usize>(),
            data.len(),
            "an array of shape {shape:?} from {} values",
            data.len()
        );
        Self {
            shape: shape.to_vec(),
            data: data.to_vec(),
        }
    }
}

impl View for &Array {
    fn dtype(&self) -> Dtype {
        Dtype::F32
    }
    fn shape(&self) -> &[usize] {
        &self.shape
    }
    fn data(&self) -> Cow<'_, [u8]> {
        // safetensors is little-endian: on such a machine the values' own
        // bytes, borrowed (a replay buffer is not copied a second time).
        #[cfg(target_endian = "little")]
        {
            // SAFETY: f32 has no padding and every byte pattern is a u8;
            // the slice covers exactly the values' memory, borrowed from
            // `self` for the Cow's lifetime.
            let bytes = unsafe {
                std::slice::from_raw_parts(self.data.as_ptr().cast::<u8>(), 4 * self.data.len())
            };
            Cow::Borrowed(bytes)
        }
        #[cfg(not(target_endian = "little"))]
        Cow::Owned(self.data.iter().flat_map(|v| v.to_le_bytes()).collect())
    }
    fn data_len(&self) -> usize {
        4 * self.data.len()
    }
}

/// Writes `tensors` to `path` (no metadata; the crate orders them by name,
/// so the bytes do not depend on the map's order).
pub fn save(tensors: &Tensors, path: &Path) -> Result<(), TensorsError> {
    safetensors::serialize_to_file(tensors.iter(), None, path)?;
    Ok(())
}

/// Reads every tensor of `path`; one that is not F32 is refused by name.
pub fn load(path: &Path) -> Result<Tensors, TensorsError> {
    let bytes = std::fs::read(path)?;
    let file = SafeTensors::deserialize(&bytes)?;
    file.tensors()
        .into_iter()
        .map(|(name, view)| {
            if view.dtype() != Dtype::F32 {
                return Err(TensorsError::NotF32 {
                    name,
                    dtype: format!("{:?}", view.dtype()),
                });
            }
            let data = view
                .data()
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                .collect();
            let shape = view.shape().to_vec();
            Ok((name, Array { shape, data }))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrays_come_back_as_written_and_other_dtypes_are_refused_by_name() {
        let dir = std::env::temp_dir().join(format!("gaitlab-tensors-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.safetensors");
        let mut t = Tensors::new();
        t.insert(
            "b".into(),
            Array::new(&[2, 3], &[1.0, -2.5, 3.0, 0.0, f32::MIN, 7.0]),
        );
        t.insert("a".into(), Array::new(&[1], &[0.125]));
        save(&t, &path).unwrap();
        assert_eq!(load(&path).unwrap(), t);
        // An F64 tensor, as another tool might write it.
        let bytes: Vec<u8> = 1.5f64.to_le_bytes().to_vec();
        let view = safetensors::tensor::TensorView::new(Dtype::F64, vec![1], &bytes).unwrap();
        safetensors::serialize_to_file([("w", view)], None, &path).unwrap();
        let err = load(&path).unwrap_err().to_string();
        assert!(err.contains("'w'") && err.contains("F64"), "{err}");
        std::fs::write(&path, b"not a safetensors file").unwrap();
        assert!(load(&path)
            .unwrap_err()
            .to_string()
            .contains("not a safetensors"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
