//! Skeleton files: RigNet's rig text format read and written, TGF and
//! reebrig's own rig JSON read, into one checked [`SkeletonRig`].
//!
//! **What.** [`parse_rig_text`] reads RigNet's text format (Xu et al. 2020,
//! "RigNet: Neural Rigging for Articulated Characters"), [`parse_tgf`] the
//! Trivial Graph Format of skeletons (libigl's `readTGF`), [`parse_rig_json`]
//! what `reebrig rig --json` writes; [`read_skeleton`] reads a file of any of
//! them or the skeleton of a skinned GLB ([`super::read_skinned_glb`]), chosen by [`SkeletonFormat::from_path`] (the extension).
//! [`rig_text_string`] and [`write_rig_text`] write the text format.
//!
//! **Place in the pipeline.** Input of the evaluation ([`crate::eval`]) and
//! of anything that starts from a given skeleton; output next to the GLB.
//!
//! **RigNet's text format**, one record per line, fields separated by
//! spaces:
//!
//! ```text
//! joints NAME X Y Z          a joint and its position (any order of joints)
//! root NAME                  the one joint without a parent
//! hier PARENT CHILD          a bone
//! skin V JOINT W JOINT W ... the weights of vertex V (0-based); no pair: unweighted
//! ```
//!
//! Blank lines and lines starting with `#` are skipped. Records may come in
//! any order (a `hier` may name a joint defined further down).
//!
//! **TGF**: `ID NAME X Y Z` (or `ID X Y Z`, the name then being the id) per
//! joint, a line `#`, then `PARENT CHILD` per bone, by id.
//!
//! **Conventions.** Joint indices are 0-based, in the order the joints are
//! defined in the file; positions are in the file's own units and frame.
//! Weights are sparse rows `(joint, weight)`, one row per vertex (the row of
//! a vertex without a `skin` line is empty), sorted by joint; the reader
//! keeps them as written (RigNet's files are normalised), the writer
//! normalises each row to sum 1.
//!
//! **Errors.** Every [`RigTextError`] names the 1-based line and the
//! offending name or value; [`SkeletonFileError`] adds the file.
//!
//! ```
//! use reebrig::io::rignet::parse_rig_text;
//! let text = "joints hips 0 1 0\njoints head 0 2 0\nroot hips\nhier hips head\n\
//!             skin 0 hips 0.25 head 0.75\nskin 1\n";
//! let rig = parse_rig_text(text, Some(2)).unwrap();
//! assert_eq!(rig.names(), ["hips", "head"]);
//! assert_eq!(rig.parents(), [None, Some(0)]);
//! assert_eq!(rig.weights().unwrap()[0], vec![(0, 0.25), (1, 0.75)]);
//! assert!(rig.weights().unwrap()[1].is_empty());
//! let again = parse_rig_text(&reebrig::io::rignet::rig_text_string(&rig), Some(2)).unwrap();
//! assert_eq!(again, rig);
//! ```

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Sparse weights of one vertex: `(joint index, weight)` pairs.
pub type WeightRow = Vec<(u32, f64)>;

/// A checked skeleton with optional skin weights: unique non-empty joint
/// names without whitespace, finite positions, exactly one root, parents
/// forming a tree, weights naming existing joints.
#[derive(Clone, Debug, PartialEq)]
pub struct SkeletonRig {
    names: Vec<String>,
    positions: Vec<[f64; 3]>,
    parents: Vec<Option<u32>>,
    weights: Option<Vec<WeightRow>>,
}

/// Why a skeleton or a rig text is not valid. `line` is 1-based (0 when
/// the skeleton was not read from a file).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RigTextError {
    /// A line that does not follow the format. Fix: correct that line.
    #[error("line {line}: {message}")]
    Syntax {
        /// The line.
        line: usize,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A coordinate or weight that is not a finite number. Fix: repair the
    /// joint or weight in the modeller and export again.
    #[error("line {line}: '{value}' is not a finite number")]
    NonFinite {
        /// The line.
        line: usize,
        /// The value as written.
        value: String,
    },
    /// Two joints with one name. Fix: rename one of them.
    #[error("line {line}: joint '{name}' is defined twice")]
    DuplicateJoint {
        /// The line of the second definition.
        line: usize,
        /// The name.
        name: String,
    },
    /// A joint name that is empty or holds whitespace (it cannot be written
    /// in the text format). Fix: rename the joint.
    #[error("line {line}: joint name '{name}' is empty or contains whitespace")]
    BadName {
        /// The line.
        line: usize,
        /// The name.
        name: String,
    },
    /// A `root`, `hier` or `skin` record names a joint that no `joints`
    /// record defines. Fix: define the joint or correct the name.
    #[error("line {line}: unknown joint '{name}'")]
    UnknownJoint {
        /// The line.
        line: usize,
        /// The name.
        name: String,
    },
    /// A joint given a second parent. Fix: keep one `hier` record per child.
    #[error("line {line}: joint '{name}' already has a parent")]
    TwoParents {
        /// The line of the second parent.
        line: usize,
        /// The child.
        name: String,
    },
    /// More than one root: a second `root` record, a `hier` making the root
    /// a child, or a joint without parent that is not the root. Fix: keep
    /// one root and give every other joint a parent.
    #[error("line {line}: joint '{name}' is a second root (the root is '{root}')")]
    TwoRoots {
        /// The line naming the second root.
        line: usize,
        /// The second root.
        name: String,
        /// The first root.
        root: String,
    },
    /// The joint a `root` record names is the child of a `hier` record.
    /// Fix: remove that `hier` record or name another root.
    #[error("line {line}: the root '{name}' is given a parent")]
    RootHasParent {
        /// The `hier` line giving the root a parent.
        line: usize,
        /// The root.
        name: String,
    },
    /// No root at all. Fix: add a `root NAME` record.
    #[error("line {line}: no root (a 'root NAME' record or a joint without parent)")]
    NoRoot {
        /// The last line of the file.
        line: usize,
    },
    /// The parents form a cycle. Fix: correct the `hier` records.
    #[error("line {line}: joint '{name}' is its own ancestor (the bones form a cycle)")]
    Cycle {
        /// The line giving the joint its parent.
        line: usize,
        /// A joint on the cycle.
        name: String,
    },
    /// A skin line for a vertex the mesh does not have. Fix: use the mesh
    /// the rig was made for.
    #[error("line {line}: vertex {vertex} out of range (the mesh has {vertices} vertices)")]
    VertexOutOfRange {
        /// The line.
        line: usize,
        /// The vertex index.
        vertex: usize,
        /// The vertex count.
        vertices: usize,
    },
    /// The skeleton has no joint. Fix: export the skeleton again.
    #[error("the skeleton has no joint")]
    Empty,
}

/// A skeleton file could not be read. The message names the file and says
/// what is wrong (the cause is part of it, not a separate `source`, so
/// that an error chain printed whole says it once).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SkeletonFileError {
    /// Opening or reading failed. Fix: check the path and permissions.
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's error.
        cause: std::io::Error,
    },
    /// The content is not a valid skeleton.
    #[error("{path}: {cause}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong, and where.
        cause: RigTextError,
    },
    /// A GLB that is not a skinned rig reebrig reads. Fix: export the rig
    /// again (joints without rest rotation).
    #[error("{path}: {cause}")]
    Glb {
        /// The file.
        path: PathBuf,
        /// What is wrong, and where.
        cause: super::skinned::SkinnedGlbError,
    },
    /// An extension that names no skeleton format read here. Fix: convert
    /// the skeleton to RigNet's text (`.txt`), TGF (`.tgf`) or reebrig's
    /// JSON (`.json`).
    #[error(
        "{path}: unknown skeleton format (extension '{extension}'); reebrig reads RigNet's text (.txt), TGF (.tgf), its own rig JSON (.json) and skinned GLB (.glb)"
    )]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// The extension seen.
        extension: String,
    },
}

/// The skeleton file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum SkeletonFormat {
    /// RigNet's rig text (`.txt`).
    RigText,
    /// Trivial Graph Format (`.tgf`).
    Tgf,
    /// reebrig's rig JSON (`.json`).
    Json,
    /// A skinned GLB (`.glb`): its skin's joints, in the skin's order.
    Glb,
}

impl SkeletonFormat {
    /// The format a file's extension names (any case), `None` for others.
    pub fn from_path(path: &Path) -> Option<SkeletonFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "txt" => Some(SkeletonFormat::RigText),
            "tgf" => Some(SkeletonFormat::Tgf),
            "json" => Some(SkeletonFormat::Json),
            "glb" => Some(SkeletonFormat::Glb),
            _ => None,
        }
    }
}

impl SkeletonRig {
    /// A checked skeleton from joint names, positions and parents (indices
    /// into the same lists), with optional weight rows (one per vertex).
    ///
    /// # Errors
    /// [`RigTextError`] with line 0 naming the joint at fault.
    pub fn try_new(
        names: Vec<String>,
        positions: Vec<[f64; 3]>,
        parents: Vec<Option<u32>>,
        weights: Option<Vec<WeightRow>>,
    ) -> Result<SkeletonRig, RigTextError> {
        let n = names.len();
        if positions.len() != n || parents.len() != n {
            return Err(RigTextError::Syntax {
                line: 0,
                message: format!(
                    "{n} names, {} positions and {} parents: one of each per joint",
                    positions.len(),
                    parents.len()
                ),
            });
        }
        let lines = vec![0; n];
        NamedJoints::new(&names, &lines)?;
        for p in &positions {
            if let Some(v) = p.iter().find(|v| !v.is_finite()) {
                return Err(RigTextError::NonFinite {
                    line: 0,
                    value: v.to_string(),
                });
            }
        }
        if let Some(&Some(p)) = parents.iter().find(|p| p.is_some_and(|p| p as usize >= n)) {
            return Err(RigTextError::UnknownJoint {
                line: 0,
                name: p.to_string(),
            });
        }
        check_tree(&names, &parents, &lines, None, 0)?;
        if let Some(rows) = &weights {
            check_rows(rows, n)?;
        }
        Ok(SkeletonRig {
            names,
            positions,
            parents,
            weights,
        })
    }

    /// A skeleton of the library, with optional per-vertex weights (for
    /// instance [`crate::rig::Rig::weights`]).
    ///
    /// # Errors
    /// [`RigTextError`] when a joint name cannot be written (empty, with
    /// whitespace or repeated) or a weight is not finite.
    pub fn from_skeleton(
        skeleton: &crate::skeleton::Skeleton,
        weights: Option<&[Vec<(crate::skeleton::JointId, f64)>]>,
    ) -> Result<SkeletonRig, RigTextError> {
        let joints = skeleton.joints();
        SkeletonRig::try_new(
            joints.iter().map(|j| j.name.clone()).collect(),
            joints.iter().map(|j| j.position).collect(),
            joints.iter().map(|j| j.parent.map(|p| p.0)).collect(),
            weights.map(|rows| {
                rows.iter()
                    .map(|r| r.iter().map(|&(j, w)| (j.0, w)).collect())
                    .collect()
            }),
        )
    }

    /// Joint names (#J).
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// Joint positions (#J).
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }
    /// Parent of each joint (#J), `None` for the root.
    pub fn parents(&self) -> &[Option<u32>] {
        &self.parents
    }
    /// Weight rows (#V), when the file had any `skin` record.
    pub fn weights(&self) -> Option<&[WeightRow]> {
        self.weights.as_deref()
    }
    /// The number of joints.
    pub fn len(&self) -> usize {
        self.names.len()
    }
    /// Never true for a checked skeleton (kept for the `len` convention).
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
    /// The root joint.
    pub fn root(&self) -> u32 {
        self.parents.iter().position(Option::is_none).unwrap_or(0) as u32
    }
    /// Bones as `(parent, child)` pairs, one per non-root joint, in joint
    /// order.
    pub fn bones(&self) -> Vec<(u32, u32)> {
        self.parents
            .iter()
            .enumerate()
            .filter_map(|(c, p)| p.map(|p| (p, c as u32)))
            .collect()
    }
    /// The number of children of each joint (#J).
    pub fn child_counts(&self) -> Vec<usize> {
        let mut counts = vec![0; self.len()];
        for p in self.parents.iter().flatten() {
            counts[*p as usize] += 1;
        }
        counts
    }
    /// The same skeleton without weights.
    pub fn without_weights(mut self) -> SkeletonRig {
        self.weights = None;
        self
    }
}

/// Name -> index of the joints, rejecting bad and repeated names.
struct NamedJoints<'a> {
    index: HashMap<&'a str, u32>,
}

impl<'a> NamedJoints<'a> {
    /// Indexes `names`; `lines[j]` is the line defining joint `j`.
    fn new(names: &'a [String], lines: &[usize]) -> Result<NamedJoints<'a>, RigTextError> {
        if names.is_empty() {
            return Err(RigTextError::Empty);
        }
        let mut index = HashMap::with_capacity(names.len());
        for (j, name) in names.iter().enumerate() {
            if name.is_empty() || name.chars().any(char::is_whitespace) {
                return Err(RigTextError::BadName {
                    line: lines[j],
                    name: name.clone(),
                });
            }
            if index.insert(name.as_str(), j as u32).is_some() {
                return Err(RigTextError::DuplicateJoint {
                    line: lines[j],
                    name: name.clone(),
                });
            }
        }
        Ok(NamedJoints { index })
    }
    /// The index of a joint named on `line`.
    fn get(&self, name: &str, line: usize) -> Result<u32, RigTextError> {
        self.index
            .get(name)
            .copied()
            .ok_or_else(|| RigTextError::UnknownJoint {
                line,
                name: name.to_string(),
            })
    }
}

/// Checks that the parents form one tree: exactly one joint without a
/// parent (`root`, when given as `(joint, line)`, must be it) and no cycle.
/// `parent_lines[j]` is the line giving joint `j` its parent (or defining
/// it); `last_line` is reported when there is no root.
fn check_tree(
    names: &[String],
    parents: &[Option<u32>],
    parent_lines: &[usize],
    root: Option<(u32, usize)>,
    last_line: usize,
) -> Result<(), RigTextError> {
    let roots: Vec<usize> = (0..parents.len())
        .filter(|&j| parents[j].is_none())
        .collect();
    let first = match root {
        Some((r, _)) => r as usize,
        None => *roots
            .first()
            .ok_or(RigTextError::NoRoot { line: last_line })?,
    };
    if let Some(&other) = roots.iter().find(|&&j| j != first) {
        return Err(RigTextError::TwoRoots {
            line: parent_lines[other],
            name: names[other].clone(),
            root: names[first].clone(),
        });
    }
    if let Some((r, _)) = root
        && parents[r as usize].is_some()
    {
        return Err(RigTextError::RootHasParent {
            line: parent_lines[r as usize],
            name: names[r as usize].clone(),
        });
    }
    // Every joint reaches the root within #J steps unless it sits on, or
    // hangs from, a cycle.
    let mut depth_known = vec![false; parents.len()];
    depth_known[first] = true;
    for start in 0..parents.len() {
        let mut path = Vec::new();
        let mut j = start;
        while !depth_known[j] {
            path.push(j);
            if path.len() > parents.len() {
                return Err(RigTextError::Cycle {
                    line: parent_lines[j],
                    name: names[j].clone(),
                });
            }
            j = parents[j].map_or(first, |p| p as usize);
        }
        for k in path {
            depth_known[k] = true;
        }
    }
    Ok(())
}

/// Checks that every weight is finite and not negative and names a joint
/// below `joints`.
fn check_rows(rows: &[WeightRow], joints: usize) -> Result<(), RigTextError> {
    for row in rows {
        for &(j, w) in row {
            if j as usize >= joints {
                return Err(RigTextError::UnknownJoint {
                    line: 0,
                    name: j.to_string(),
                });
            }
            if !w.is_finite() || w < 0.0 {
                return Err(RigTextError::NonFinite {
                    line: 0,
                    value: w.to_string(),
                });
            }
        }
    }
    Ok(())
}

/// Parses a finite number written on `line`.
fn number(token: &str, line: usize) -> Result<f64, RigTextError> {
    let v: f64 = token.parse().map_err(|_| RigTextError::Syntax {
        line,
        message: format!("'{token}' is not a number"),
    })?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(RigTextError::NonFinite {
            line,
            value: token.to_string(),
        })
    }
}

/// Parses three coordinates.
fn point(tokens: &[&str], line: usize) -> Result<[f64; 3], RigTextError> {
    Ok([
        number(tokens[0], line)?,
        number(tokens[1], line)?,
        number(tokens[2], line)?,
    ])
}

/// A syntax error for a record with the wrong number of fields.
fn fields(line: usize, record: &str, expected: &str) -> RigTextError {
    RigTextError::Syntax {
        line,
        message: format!("'{record}' expects {expected}"),
    }
}

/// The records of a rig text, split by kind, each with its line.
#[derive(Default)]
struct RigRecords<'a> {
    joints: Vec<(usize, &'a str, [f64; 3])>,
    roots: Vec<(usize, &'a str)>,
    hier: Vec<(usize, &'a str, &'a str)>,
    skin: Vec<(usize, Vec<&'a str>)>,
    last_line: usize,
}

/// Splits a rig text into records (first pass: joints may be named before
/// they are defined).
fn rig_records(text: &str) -> Result<RigRecords<'_>, RigTextError> {
    let mut r = RigRecords::default();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        r.last_line = line;
        let t: Vec<&str> = raw.split_whitespace().collect();
        match t.first().copied() {
            None => {}
            Some(c) if c.starts_with('#') => {}
            Some("joints") if t.len() == 5 => r.joints.push((line, t[1], point(&t[2..], line)?)),
            Some("joints") => return Err(fields(line, "joints", "NAME X Y Z")),
            Some("root") if t.len() == 2 => r.roots.push((line, t[1])),
            Some("root") => return Err(fields(line, "root", "NAME")),
            Some("hier") if t.len() == 3 => r.hier.push((line, t[1], t[2])),
            Some("hier") => return Err(fields(line, "hier", "PARENT CHILD")),
            Some("skin") if t.len().is_multiple_of(2) => r.skin.push((line, t[1..].to_vec())),
            Some("skin") => return Err(fields(line, "skin", "V followed by JOINT W pairs")),
            Some(other) => {
                return Err(RigTextError::Syntax {
                    line,
                    message: format!(
                        "unknown record '{other}' (expected joints, root, hier or skin)"
                    ),
                });
            }
        }
    }
    Ok(r)
}

/// Makes `p` the parent of `c` (a bone read on `line`), refusing a second
/// parent; `lines[c]` becomes that line.
fn set_parent(
    parents: &mut [Option<u32>],
    lines: &mut [usize],
    names: &[String],
    (p, c): (u32, u32),
    line: usize,
) -> Result<(), RigTextError> {
    if parents[c as usize].is_some() {
        return Err(RigTextError::TwoParents {
            line,
            name: names[c as usize].clone(),
        });
    }
    parents[c as usize] = Some(p);
    lines[c as usize] = line;
    Ok(())
}

/// Parses RigNet's rig text. With `vertices` (the mesh's vertex count),
/// skin lines are checked against it and the weights have one row per
/// vertex; without, one row per vertex up to the largest named.
///
/// # Errors
/// [`RigTextError`] naming the line and the offending name or value.
pub fn parse_rig_text(text: &str, vertices: Option<usize>) -> Result<SkeletonRig, RigTextError> {
    let r = rig_records(text)?;
    let names: Vec<String> = r.joints.iter().map(|j| j.1.to_string()).collect();
    let mut lines: Vec<usize> = r.joints.iter().map(|j| j.0).collect();
    let named = NamedJoints::new(&names, &lines)?;
    let mut root = None;
    for &(line, name) in &r.roots {
        let j = named.get(name, line)?;
        if let Some((first, _)) = root
            && first != j
        {
            return Err(RigTextError::TwoRoots {
                line,
                name: name.to_string(),
                root: names[first as usize].clone(),
            });
        }
        root = Some((j, line));
    }
    let mut parents = vec![None; names.len()];
    for &(line, p, c) in &r.hier {
        let (p, c) = (named.get(p, line)?, named.get(c, line)?);
        set_parent(&mut parents, &mut lines, &names, (p, c), line)?;
    }
    check_tree(&names, &parents, &lines, root, r.last_line)?;
    let weights = if r.skin.is_empty() {
        None
    } else {
        Some(skin_rows(&r.skin, &named, vertices)?)
    };
    Ok(SkeletonRig {
        positions: r.joints.iter().map(|j| j.2).collect(),
        names,
        parents,
        weights,
    })
}

/// The weight rows of the `skin` records (each `V JOINT W ...`).
fn skin_rows(
    records: &[(usize, Vec<&str>)],
    named: &NamedJoints<'_>,
    vertices: Option<usize>,
) -> Result<Vec<WeightRow>, RigTextError> {
    let mut rows: Vec<WeightRow> = vec![Vec::new(); vertices.unwrap_or(0)];
    for (line, t) in records {
        let line = *line;
        let v: usize = t[0].parse().map_err(|_| RigTextError::Syntax {
            line,
            message: format!("'{}' is not a vertex index", t[0]),
        })?;
        if let Some(n) = vertices
            && v >= n
        {
            return Err(RigTextError::VertexOutOfRange {
                line,
                vertex: v,
                vertices: n,
            });
        }
        if v >= rows.len() {
            rows.resize(v + 1, Vec::new());
        }
        let mut row = Vec::with_capacity(t.len() / 2);
        for pair in t[1..].chunks(2) {
            let w = number(pair[1], line)?;
            if w < 0.0 {
                return Err(RigTextError::Syntax {
                    line,
                    message: format!("negative weight {}", pair[1]),
                });
            }
            row.push((named.get(pair[0], line)?, w));
        }
        row.sort_by_key(|e| e.0);
        rows[v] = row;
    }
    Ok(rows)
}

/// Parses a TGF skeleton: `ID NAME X Y Z` (or `ID X Y Z`) per joint, `#`,
/// then `PARENT CHILD` per bone by id.
///
/// # Errors
/// [`RigTextError`] naming the line and the offending id or value.
pub fn parse_tgf(text: &str) -> Result<SkeletonRig, RigTextError> {
    let mut ids: HashMap<&str, u32> = HashMap::new();
    let (mut names, mut positions, mut lines) = (Vec::new(), Vec::new(), Vec::new());
    let mut parents: Vec<Option<u32>> = Vec::new();
    let mut edges = false;
    let mut last_line = 0;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        last_line = line;
        let t: Vec<&str> = raw.split_whitespace().collect();
        if t.is_empty() {
            continue;
        }
        if t[0] == "#" {
            edges = true;
            continue;
        }
        if !edges {
            let (name, xyz) = match t.len() {
                4 => (t[0], &t[1..4]),
                n if n >= 5 => (t[1], &t[2..5]),
                _ => return Err(fields(line, "a TGF joint", "ID NAME X Y Z")),
            };
            if ids.insert(t[0], names.len() as u32).is_some() {
                return Err(RigTextError::DuplicateJoint {
                    line,
                    name: t[0].to_string(),
                });
            }
            names.push(name.to_string());
            positions.push(point(xyz, line)?);
            lines.push(line);
            parents.push(None);
            continue;
        }
        if t.len() < 2 {
            return Err(fields(line, "a TGF bone", "PARENT CHILD"));
        }
        let id = |s: &str| {
            ids.get(s)
                .copied()
                .ok_or_else(|| RigTextError::UnknownJoint {
                    line,
                    name: s.to_string(),
                })
        };
        let (p, c) = (id(t[0])?, id(t[1])?);
        set_parent(&mut parents, &mut lines, &names, (p, c), line)?;
    }
    NamedJoints::new(&names, &lines)?;
    check_tree(&names, &parents, &lines, None, last_line)?;
    Ok(SkeletonRig {
        names,
        positions,
        parents,
        weights: None,
    })
}

/// Parses the rig JSON `reebrig rig --json` writes (`joints`: name,
/// position, parent; `weights`: `indices` and `weights` rows). Positions
/// are those of the file (the export frame).
///
/// # Errors
/// [`RigTextError::Syntax`] with the JSON parser's line, or the checks of
/// [`SkeletonRig::try_new`].
pub fn parse_rig_json(text: &str) -> Result<SkeletonRig, RigTextError> {
    #[derive(serde::Deserialize)]
    struct JointIn {
        name: String,
        position: [f64; 3],
        parent: Option<u32>,
    }
    #[derive(serde::Deserialize)]
    struct WeightsIn {
        indices: Vec<Vec<u32>>,
        weights: Vec<Vec<f64>>,
    }
    #[derive(serde::Deserialize)]
    struct RigIn {
        joints: Vec<JointIn>,
        weights: Option<WeightsIn>,
    }
    let rig: RigIn = serde_json::from_str(text).map_err(|e| RigTextError::Syntax {
        line: e.line(),
        message: e.to_string(),
    })?;
    let weights = rig.weights.map(|w| {
        w.indices
            .iter()
            .zip(&w.weights)
            .map(|(js, ws)| sparse_row(js, ws))
            .collect()
    });
    let (names, rest): (Vec<String>, Vec<_>) = rig
        .joints
        .into_iter()
        .map(|j| (j.name, (j.position, j.parent)))
        .unzip();
    let (positions, parents) = rest.into_iter().unzip();
    SkeletonRig::try_new(names, positions, parents, weights)
}

/// A sparse row from fixed-size influence slots: zero weights dropped,
/// repeated joints summed, sorted by joint.
fn sparse_row(joints: &[u32], weights: &[f64]) -> WeightRow {
    let mut row: WeightRow = Vec::with_capacity(joints.len());
    for (&j, &w) in joints.iter().zip(weights) {
        if w <= 0.0 {
            continue;
        }
        crate::skin::add_weight(&mut row, j, w);
    }
    row.sort_by_key(|e| e.0);
    row
}

/// Reads a skeleton file of any [`SkeletonFormat`], chosen by extension.
/// `vertices`, when known, checks the skin lines of a rig text against the
/// mesh's vertex count.
///
/// # Errors
/// [`SkeletonFileError`] naming the file (and the line).
pub fn read_skeleton(
    path: &Path,
    vertices: Option<usize>,
) -> Result<SkeletonRig, SkeletonFileError> {
    let format =
        SkeletonFormat::from_path(path).ok_or_else(|| SkeletonFileError::UnknownFormat {
            path: path.to_path_buf(),
            extension: path
                .extension()
                .map(|e| e.to_string_lossy().into_owned())
                .unwrap_or_default(),
        })?;
    let io = |cause| SkeletonFileError::Io {
        path: path.to_path_buf(),
        cause,
    };
    if format == SkeletonFormat::Glb {
        let bytes = std::fs::read(path).map_err(io)?;
        return super::read_skinned_glb(&bytes)
            .map_err(|cause| SkeletonFileError::Glb {
                path: path.to_path_buf(),
                cause,
            })
            .and_then(|r| {
                r.skeleton_rig()
                    .map_err(|cause| SkeletonFileError::Invalid {
                        path: path.to_path_buf(),
                        cause,
                    })
            });
    }
    let text = std::fs::read_to_string(path).map_err(io)?;
    let parsed = match format {
        SkeletonFormat::RigText => parse_rig_text(&text, vertices),
        SkeletonFormat::Tgf => parse_tgf(&text),
        SkeletonFormat::Json => parse_rig_json(&text),
        SkeletonFormat::Glb => unreachable!("read above"),
    };
    parsed.map_err(|cause| SkeletonFileError::Invalid {
        path: path.to_path_buf(),
        cause,
    })
}

/// The rig text of a skeleton: `joints` in joint order, `root`, `hier` in
/// joint order of the child, then one `skin` line per weight row, each row
/// normalised to sum 1 (zero weights dropped; an all-zero row is written
/// as an empty skin line). Numbers use the shortest text that reads back
/// to the same `f64`, so the output is deterministic.
pub fn rig_text_string(rig: &SkeletonRig) -> String {
    let mut out = String::new();
    for (name, p) in rig.names.iter().zip(&rig.positions) {
        let _ = writeln!(out, "joints {name} {} {} {}", p[0], p[1], p[2]);
    }
    let _ = writeln!(out, "root {}", rig.names[rig.root() as usize]);
    for (p, c) in rig.bones() {
        let _ = writeln!(
            out,
            "hier {} {}",
            rig.names[p as usize], rig.names[c as usize]
        );
    }
    for (v, row) in rig.weights.iter().flatten().enumerate() {
        let _ = write!(out, "skin {v}");
        let total: f64 = row.iter().map(|e| e.1).sum();
        for &(j, w) in row.iter().filter(|e| e.1 > 0.0) {
            let _ = write!(out, " {} {}", rig.names[j as usize], w / total);
        }
        out.push('\n');
    }
    out
}

/// Writes [`rig_text_string`] to `path` atomically (temporary file, then
/// rename: an error leaves no half-written file).
///
/// # Errors
/// [`super::WriteError::Io`] naming the path.
pub fn write_rig_text(path: &Path, rig: &SkeletonRig) -> Result<(), super::WriteError> {
    let text = rig_text_string(rig);
    super::atomic_write(path, |w| w.write_all(text.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO: &str =
        "joints a 0 0 0\njoints b 0 1 0\njoints c 1 1 0\nroot a\nhier a b\nhier b c\n";

    /// The error of a text with one line replaced or appended.
    fn error_of(text: &str) -> RigTextError {
        parse_rig_text(text, Some(3)).expect_err("the text is invalid")
    }

    #[test]
    fn reads_joints_parents_and_weights() {
        let text = format!("{TWO}skin 2 c 0.5 a 0.5\n");
        let rig = parse_rig_text(&text, Some(4)).unwrap();
        assert_eq!(rig.names(), ["a", "b", "c"]);
        assert_eq!(rig.positions()[2], [1.0, 1.0, 0.0]);
        assert_eq!(rig.parents(), [None, Some(0), Some(1)]);
        let w = rig.weights().unwrap();
        assert_eq!(w.len(), 4);
        assert_eq!(w[2], vec![(0, 0.5), (2, 0.5)]);
        assert!(w[0].is_empty() && w[3].is_empty());
        assert_eq!(rig.child_counts(), [1, 1, 0]);
    }

    #[test]
    fn records_in_any_order() {
        let text = "hier a b\nroot a\njoints b 0 1 0\njoints a 0 0 0\n";
        let rig = parse_rig_text(text, None).unwrap();
        assert_eq!(rig.names(), ["b", "a"]);
        assert_eq!(rig.parents(), [Some(1), None]);
        assert!(rig.weights().is_none());
    }

    #[test]
    fn bad_files_name_line_and_culprit() {
        let cases: Vec<(String, RigTextError)> = vec![
            (
                format!("{TWO}hier zed c\n"),
                RigTextError::UnknownJoint {
                    line: 7,
                    name: "zed".into(),
                },
            ),
            (
                "joints a 0 0 0\njoints b 0 1 0\nroot a\nhier a b\nhier b a\n".into(),
                RigTextError::RootHasParent {
                    line: 5,
                    name: "a".into(),
                },
            ),
            (
                "joints a 0 0 0\njoints b 0 1 0\njoints c 0 2 0\nroot a\nhier c b\nhier b c\n"
                    .into(),
                RigTextError::Cycle {
                    line: 6,
                    name: "c".into(),
                },
            ),
            (
                format!("{TWO}root b\n"),
                RigTextError::TwoRoots {
                    line: 7,
                    name: "b".into(),
                    root: "a".into(),
                },
            ),
            (
                "joints a 0 0 0\njoints b 0 1 0\n".into(),
                RigTextError::TwoRoots {
                    line: 2,
                    name: "b".into(),
                    root: "a".into(),
                },
            ),
            (
                "joints a 0 0 0\njoints b 0 NaN 0\n".into(),
                RigTextError::NonFinite {
                    line: 2,
                    value: "NaN".into(),
                },
            ),
            (
                "joints a 0 0 0\njoints a 0 1 0\n".into(),
                RigTextError::DuplicateJoint {
                    line: 2,
                    name: "a".into(),
                },
            ),
            (
                format!("{TWO}skin 0 q 1\n"),
                RigTextError::UnknownJoint {
                    line: 7,
                    name: "q".into(),
                },
            ),
            (
                format!("{TWO}skin 3 a 1\n"),
                RigTextError::VertexOutOfRange {
                    line: 7,
                    vertex: 3,
                    vertices: 3,
                },
            ),
            (
                "joints a 0 0 inf\n".into(),
                RigTextError::NonFinite {
                    line: 1,
                    value: "inf".into(),
                },
            ),
        ];
        for (text, expected) in cases {
            assert_eq!(error_of(&text), expected, "{text}");
        }
        let no_root = "joints a 0 0 0\njoints b 0 1 0\nhier a b\nhier b a\n";
        assert!(matches!(
            parse_rig_text(no_root, None),
            Err(RigTextError::TwoParents { .. } | RigTextError::NoRoot { .. })
        ));
        let message = error_of(&format!("{TWO}hier zed c\n")).to_string();
        assert!(
            message.contains("line 7") && message.contains("zed"),
            "{message}"
        );
    }

    #[test]
    fn writer_normalises_and_reads_back() {
        let rig = SkeletonRig::try_new(
            vec!["a".into(), "b".into()],
            vec![[0.0, 0.0, 0.0], [0.25, 1.0, -3.5]],
            vec![None, Some(0)],
            Some(vec![vec![(0, 1.0), (1, 3.0)], vec![], vec![(1, 2.0)]]),
        )
        .unwrap();
        let text = rig_text_string(&rig);
        assert_eq!(
            text,
            "joints a 0 0 0\njoints b 0.25 1 -3.5\nroot a\nhier a b\n\
             skin 0 a 0.25 b 0.75\nskin 1\nskin 2 b 1\n"
        );
        let back = parse_rig_text(&text, Some(3)).unwrap();
        assert_eq!(back.names(), rig.names());
        assert_eq!(back.positions(), rig.positions());
        assert_eq!(back.weights().unwrap()[0], vec![(0, 0.25), (1, 0.75)]);
        let dir = std::env::temp_dir().join(format!("reebrig-rignet-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("rig.txt");
        write_rig_text(&path, &rig).unwrap();
        let read = read_skeleton(&path, Some(3)).unwrap();
        assert_eq!(read, back);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn tgf_and_json_read_the_same_skeleton() {
        let tgf = "1 a 0 0 0\n2 b 0 1 0\n3 c 1 1 0\n#\n1 2\n2 3\n";
        let from_tgf = parse_tgf(tgf).unwrap();
        let from_text = parse_rig_text(TWO, None).unwrap();
        assert_eq!(from_tgf, from_text);
        let json = r#"{"joints": [
            {"name": "a", "position": [0, 0, 0], "parent": null, "side": "center", "twin": null},
            {"name": "b", "position": [0, 1, 0], "parent": 0, "side": "center", "twin": null},
            {"name": "c", "position": [1, 1, 0], "parent": 1, "side": "center", "twin": null}],
            "weights": {"indices": [[2,0,0,0]], "weights": [[1.0,0,0,0]]}}"#;
        let from_json = parse_rig_json(json).unwrap();
        assert_eq!(from_json.clone().without_weights(), from_text);
        assert_eq!(from_json.weights().unwrap()[0], vec![(2, 1.0)]);
        assert!(matches!(
            parse_tgf("1 a 0 0 0\n#\n1 9\n"),
            Err(RigTextError::UnknownJoint { line: 3, .. })
        ));
    }
}
