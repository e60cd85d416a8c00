//! The meshes the server keeps: a small least-recently-used store. A mesh
//! uploaded beyond [`CAPACITY`] pushes out the one used longest ago (its id
//! then answers 404, and the page uploads it again).

use reebrig::Rigger;
use reebrig::export::ExportOptions;
use reebrig::mesh::RawMesh;
use reebrig::rig::Rig;
use reebrig::skin::SkinWeights;
use std::collections::VecDeque;
use std::sync::{Arc, Mutex, PoisonError};

/// How many meshes are kept (each with its rigger's cached stages: a few
/// hundred MB for a mesh of a million vertices).
pub const CAPACITY: usize = 4;

/// One uploaded mesh with its pipeline.
pub struct Entry {
    /// The file's name as given (for download names and messages).
    pub name: String,
    /// The mesh as read.
    pub raw: RawMesh,
    /// The pipeline with every stage's result kept.
    pub rigger: Rigger<'static>,
    /// The last rig made, with the options of its files.
    pub last: Option<Last>,
}

/// The last rig of a mesh and what its downloads need.
pub struct Last {
    /// The rig.
    pub rig: Rig,
    /// Its weights, checked for export.
    pub weights: SkinWeights,
    /// The frame of the GLB and BVH (`up`, `scale`).
    pub export: ExportOptions,
    /// The JSON of `reebrig rig --json`.
    pub json: String,
}

/// A kept value, shared by the requests on it (one at a time).
pub type Shared<T> = Arc<Mutex<T>>;

/// The least-recently-used store of up to `capacity` values by id.
pub struct Store<T> {
    inner: Mutex<Inner<T>>,
    capacity: usize,
}

struct Inner<T> {
    /// The next id's number.
    next: u64,
    /// The values, most recently used first.
    entries: VecDeque<(String, Shared<T>)>,
}

impl<T> Store<T> {
    /// An empty store holding up to `capacity` values (at least one).
    pub fn new(capacity: usize) -> Self {
        Store {
            inner: Mutex::new(Inner {
                next: 1,
                entries: VecDeque::new(),
            }),
            capacity: capacity.max(1),
        }
    }

    /// Keeps `value` under a new id (returned), most recently used; drops
    /// the least recently used beyond the capacity.
    pub fn insert(&self, value: T) -> String {
        let mut inner = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
        let id = format!("m{}", inner.next);
        inner.next += 1;
        inner
            .entries
            .push_front((id.clone(), Arc::new(Mutex::new(value))));
        inner.entries.truncate(self.capacity);
        id
    }

    /// The value of `id`, now the most recently used; `None` when unknown
    /// or dropped.
    pub fn get(&self, id: &str) -> Option<Shared<T>> {
        let mut inner = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
        let at = inner.entries.iter().position(|(k, _)| k == id)?;
        let entry = inner.entries.remove(at)?;
        let value = Arc::clone(&entry.1);
        inner.entries.push_front(entry);
        Some(value)
    }
}
