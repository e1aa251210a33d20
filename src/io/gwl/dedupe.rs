//! Block files by content: a fast hash of a block's quantized pattern, confirmed by comparing
//! the vectors, so a hash collision never merges two different blocks.

/// Block files by content: a fast hash of the quantized pattern, confirmed by comparing the
/// vectors (a hash collision never merges two different blocks).
#[derive(Default)]
pub(super) struct Dedupe {
    pub(super) by_hash: std::collections::HashMap<u64, Vec<usize>>,
    pub(super) keys: Vec<(usize, Vec<i64>)>,
}

impl Dedupe {
    fn hash(q: &[i64]) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = rustc_hash::FxHasher::default();
        q.hash(&mut h);
        h.finish()
    }

    /// The file holding `q`, if any.
    pub(super) fn find(&self, q: &[i64]) -> Option<usize> {
        self.by_hash
            .get(&Self::hash(q))?
            .iter()
            .find(|&&k| self.keys[k].1 == q)
            .map(|&k| self.keys[k].0)
    }

    pub(super) fn insert(&mut self, q: Vec<i64>, file: usize) {
        self.by_hash
            .entry(Self::hash(&q))
            .or_default()
            .push(self.keys.len());
        self.keys.push((file, q));
    }
}
