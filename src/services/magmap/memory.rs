//! Exact accounting of the bytes a model allocates for its matrices.
//!
//! Every matrix or vector whose size grows with the data or the basis is
//! allocated through a [`MemMeter`] as a [`Tracked`] buffer; creating one adds
//! `8 · rows · cols` bytes to the meter's current count and dropping it
//! subtracts them again, and the meter keeps the highest count it has seen.
//! Fixed-size temporaries (3-vectors, hyperparameter vectors, one
//! basis-function row of length `m`) are not counted: they are bounded by a
//! few kilobytes whatever the data.

use std::ops::{Deref, DerefMut};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::DMatrix;

/// A current and a peak byte count, shared by every buffer of one model.
#[derive(Debug, Default)]
pub struct MemMeter {
    current: AtomicUsize,
    peak: AtomicUsize,
}

impl MemMeter {
    /// A new meter at zero, shared through an `Arc`.
    pub fn new() -> Arc<MemMeter> {
        Arc::new(MemMeter::default())
    }

    /// Bytes held now by live tracked buffers.
    pub fn current(&self) -> usize {
        self.current.load(Ordering::Relaxed)
    }

    /// The highest number of bytes held at once since the meter was made.
    pub fn peak(&self) -> usize {
        self.peak.load(Ordering::Relaxed)
    }

    fn add(&self, bytes: usize) {
        let now = self.current.fetch_add(bytes, Ordering::Relaxed) + bytes;
        self.peak.fetch_max(now, Ordering::Relaxed);
    }

    fn sub(&self, bytes: usize) {
        self.current.fetch_sub(bytes, Ordering::Relaxed);
    }
}

/// A column-major `f64` matrix whose bytes are counted by a [`MemMeter`].
#[derive(Debug)]
pub struct Tracked {
    mat: DMatrix<f64>,
    meter: Arc<MemMeter>,
}

impl Tracked {
    /// A `rows × cols` matrix of zeros, counted by `meter`.
    pub fn zeros(meter: &Arc<MemMeter>, rows: usize, cols: usize) -> Tracked {
        meter.add(8 * rows * cols);
        Tracked {
            mat: DMatrix::zeros(rows, cols),
            meter: Arc::clone(meter),
        }
    }

    /// A counted copy of `src`.
    pub fn copy_of(meter: &Arc<MemMeter>, src: &DMatrix<f64>) -> Tracked {
        meter.add(8 * src.len());
        Tracked {
            mat: src.clone(),
            meter: Arc::clone(meter),
        }
    }
}

impl Clone for Tracked {
    fn clone(&self) -> Self {
        Tracked::copy_of(&self.meter, &self.mat)
    }
}

impl Drop for Tracked {
    fn drop(&mut self) {
        self.meter.sub(8 * self.mat.len());
    }
}

impl Deref for Tracked {
    type Target = DMatrix<f64>;
    fn deref(&self) -> &DMatrix<f64> {
        &self.mat
    }
}

impl DerefMut for Tracked {
    fn deref_mut(&mut self) -> &mut DMatrix<f64> {
        &mut self.mat
    }
}
