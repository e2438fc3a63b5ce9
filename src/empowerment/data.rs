//! Training data: per-human triples (z_t, a_t, z_{t+1}) with the human's v_max, stored as a small
//! JSON header and little-endian f32 rows.

use std::io::Read;
use std::path::Path;

use burn::prelude::*;

use super::model::ACTION_DIM;
use crate::rng::NoiseRng;

/// The triples of many episodes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Triples {
    pub z_dim: usize,
    /// [len, z_dim]
    pub z: Vec<f32>,
    /// [len, 2] in m/s, in the map's frame
    pub a: Vec<f32>,
    /// [len, z_dim]
    pub z_next: Vec<f32>,
    /// [len]
    pub v_max: Vec<f32>,
}

#[derive(Debug, thiserror::Error)]
pub enum DataError {
    #[error(transparent)]
    Store(#[from] crate::store::StoreError),
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("{path}: not a triples file ({message}); make it with `empowernav empowerment collect`")]
    Format { path: String, message: String },
}

const MAGIC: &[u8; 8] = b"ENTRIPv1";

impl Triples {
    pub fn new(z_dim: usize) -> Self {
        Self { z_dim, ..Default::default() }
    }

    pub fn len(&self) -> usize {
        self.v_max.len()
    }

    pub fn is_empty(&self) -> bool {
        self.v_max.is_empty()
    }

    pub fn push(&mut self, z: &[f32], a: [f32; 2], z_next: &[f32], v_max: f32) {
        self.z.extend_from_slice(z);
        self.a.extend_from_slice(&a);
        self.z_next.extend_from_slice(z_next);
        self.v_max.push(v_max);
    }

    pub fn extend(&mut self, other: &Triples) {
        self.z.extend_from_slice(&other.z);
        self.a.extend_from_slice(&other.a);
        self.z_next.extend_from_slice(&other.z_next);
        self.v_max.extend_from_slice(&other.v_max);
    }

    /// Writes the file atomically.
    pub fn save(&self, path: &Path) -> Result<(), DataError> {
        let mut bytes = Vec::with_capacity(16 + 4 * (self.z.len() * 2 + self.a.len() + self.len()));
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&(self.z_dim as u32).to_le_bytes());
        bytes.extend_from_slice(&(self.len() as u32).to_le_bytes());
        for block in [&self.z, &self.a, &self.z_next, &self.v_max] {
            for x in block.iter() {
                bytes.extend_from_slice(&x.to_le_bytes());
            }
        }
        Ok(crate::store::write_atomic(path, &bytes)?)
    }

    pub fn load(path: &Path) -> Result<Self, DataError> {
        let io =
            |e: std::io::Error| DataError::Io { path: path.display().to_string(), message: e.to_string() };
        let format = |m: &str| DataError::Format { path: path.display().to_string(), message: m.into() };
        let mut bytes = Vec::new();
        std::fs::File::open(path).map_err(io)?.read_to_end(&mut bytes).map_err(io)?;
        if bytes.len() < 16 || &bytes[..8] != MAGIC {
            return Err(format("wrong header"));
        }
        let z_dim = u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize;
        let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        let floats = len * (2 * z_dim + ACTION_DIM + 1);
        if bytes.len() != 16 + 4 * floats {
            return Err(format(&format!(
                "{} bytes, expected {} for {len} triples of z_dim {z_dim}",
                bytes.len(),
                16 + 4 * floats
            )));
        }
        let mut values = bytes[16..].chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap()));
        let mut take = |n: usize| values.by_ref().take(n).collect::<Vec<f32>>();
        let z = take(len * z_dim);
        let a = take(len * ACTION_DIM);
        let z_next = take(len * z_dim);
        let v_max = take(len);
        if [&z, &a, &z_next, &v_max].iter().any(|block| block.iter().any(|x| !x.is_finite())) {
            return Err(format("holds NaN or infinite values"));
        }
        if v_max.iter().any(|&v| v <= 0.0) {
            return Err(format("holds a v_max that is not positive"));
        }
        Ok(Self { z_dim, z, a, z_next, v_max })
    }

    /// A mini-batch of the given rows as tensors: (z, a, z', v_max [n, 1]).
    pub fn batch(&self, rows: &[usize], device: &Device) -> Batch {
        let d = self.z_dim;
        let n = rows.len();
        let mut z = Vec::with_capacity(n * d);
        let mut z_next = Vec::with_capacity(n * d);
        let mut a = Vec::with_capacity(n * ACTION_DIM);
        let mut v = Vec::with_capacity(n);
        for &r in rows {
            z.extend_from_slice(&self.z[r * d..(r + 1) * d]);
            z_next.extend_from_slice(&self.z_next[r * d..(r + 1) * d]);
            a.extend_from_slice(&self.a[r * ACTION_DIM..(r + 1) * ACTION_DIM]);
            v.push(self.v_max[r]);
        }
        let t =
            |data: Vec<f32>, cols: usize| Tensor::<2>::from_data(TensorData::new(data, [n, cols]), device);
        Batch { z: t(z, d), a: t(a, ACTION_DIM), z_next: t(z_next, d), v_max: t(v, 1) }
    }

    /// `size` row indices drawn uniformly with replacement.
    pub fn sample_rows(&self, rng: &mut NoiseRng, size: usize) -> Vec<usize> {
        (0..size).map(|_| rng.below(self.len())).collect()
    }
}

/// One mini-batch.
#[derive(Clone, Debug)]
pub struct Batch {
    pub z: Tensor<2>,
    pub a: Tensor<2>,
    pub z_next: Tensor<2>,
    pub v_max: Tensor<2>,
}
