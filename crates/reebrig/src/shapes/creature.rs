//! Capsule creatures with a known skeleton: the ground truth of the
//! skeleton stages (their tests measure the chamfer distance of the rigged
//! joints to the true bones, one branch per limb, left/right twins,
//! rotational classes).
//!
//! A creature is the smooth union of tapered capsules along its bones
//! (plus a rounded box for the hand's palm), meshed by surface nets (see
//! the module doc of [`crate::shapes`]). Its [`TrueSkeleton`] lists joints
//! in parent-before-child order with the root first; every bone is the
//! segment from a joint to its parent, and every joint's radius is the
//! capsule radius there, so every joint lies inside the surface at a
//! depth of at least half its radius (tested).
//!
//! Frame: +Y up, facing +X, the creature's right is +Z; names use `left`
//! (z < 0) and `right` (z > 0). All four creatures
//! are exactly mirror-symmetric about z = 0 (function and grid), so the
//! joints of a `left_*` / `right_*` pair are exact mirror images and the
//! mesh maps exactly onto itself under z -> -z: every vertex's reflection
//! is bitwise another vertex, and reflected faces are faces.
//! The octopus also has the rotational symmetry of its arms about the y
//! axis (up to the grid).
//!
//! Knobs ([`CreatureParams`]): `resolution` sets the cost and vertex
//! count (about `resolution^2` vertices; 64 builds in 25-45 ms of CPU in
//! a debug build), the limb
//! multipliers change the proportions within the ranges where the limbs
//! stay apart (tested at the range ends).

use super::implicit::{Model, Prim, mesh_implicit};
use crate::mesh::{ManifoldMesh, VertexId, vec3};

/// The true skeleton of a procedural creature. All vectors have one entry
/// per joint; joint 0 is the root and `parents[i] < i` for every other
/// joint.
#[derive(Clone, Debug, PartialEq)]
pub struct TrueSkeleton {
    /// Joint positions, in the mesh's coordinates.
    pub joints: Vec<[f64; 3]>,
    /// Parent joint of each joint; `None` only for the root (joint 0).
    pub parents: Vec<Option<usize>>,
    /// Unique joint names, e.g. `"spine"`, `"front_left_elbow"`,
    /// `"index_tip"`, `"arm3_tip"`; left/right twins differ only by the
    /// words `left` / `right`.
    pub names: Vec<String>,
    /// Radius of the limb at each joint (the capsule radius there).
    pub radii: Vec<f64>,
}

impl TrueSkeleton {
    /// Number of joints.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// True when there is no joint (never for a built creature).
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// The bones as `[parent, child]` joint index pairs, in child order.
    ///
    /// ```
    /// let c = reebrig::shapes::quadruped(&Default::default());
    /// assert_eq!(c.skeleton.bones().len(), c.skeleton.len() - 1);
    /// ```
    pub fn bones(&self) -> Vec<[usize; 2]> {
        self.parents
            .iter()
            .enumerate()
            .filter_map(|(c, p)| p.map(|p| [p, c]))
            .collect()
    }

    /// Joints without children (the limb tips: feet, head, tail, fingers),
    /// in increasing index.
    ///
    /// ```
    /// let c = reebrig::shapes::hand(&Default::default());
    /// assert_eq!(c.skeleton.leaves().len(), 6); // five finger tips and the wrist
    /// ```
    pub fn leaves(&self) -> Vec<usize> {
        let mut has_child = vec![false; self.len()];
        for p in self.parents.iter().flatten() {
            has_child[*p] = true;
        }
        (0..self.len()).filter(|&i| !has_child[i]).collect()
    }

    /// Index of the joint with this name.
    ///
    /// ```
    /// let c = reebrig::shapes::biped(&Default::default());
    /// assert_eq!(c.skeleton.index_of("pelvis"), Some(0));
    /// ```
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Left/right twin pairs `(left, right)`, matched by name (the name
    /// with `left` replaced by `right`), in increasing left index.
    ///
    /// ```
    /// let c = reebrig::shapes::quadruped(&Default::default());
    /// assert_eq!(c.skeleton.twins().len(), 6); // hip, knee, foot of 2 leg pairs
    /// ```
    pub fn twins(&self) -> Vec<(usize, usize)> {
        self.names
            .iter()
            .enumerate()
            .filter(|(_, n)| n.contains("left"))
            .filter_map(|(i, n)| self.index_of(&n.replace("left", "right")).map(|j| (i, j)))
            .collect()
    }

    /// Distance from `p` to the nearest bone segment (to the root joint
    /// when there is no bone).
    ///
    /// ```
    /// let c = reebrig::shapes::biped(&Default::default());
    /// let s = &c.skeleton;
    /// assert_eq!(s.distance_to_bones(s.joints[3]), 0.0);
    /// ```
    pub fn distance_to_bones(&self, p: [f64; 3]) -> f64 {
        let bones = self.bones();
        if bones.is_empty() {
            return self
                .joints
                .first()
                .map_or(f64::INFINITY, |&j| vec3::dist(p, j));
        }
        bones
            .iter()
            .map(|&[a, b]| vec3::point_segment_distance(p, self.joints[a], self.joints[b]))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Which creature to build with [`creature`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum CreatureKind {
    /// [`quadruped`]: body, neck, head, tail, four legs.
    Quadruped,
    /// [`biped`]: torso, neck, head, two arms, two legs with feet.
    Biped,
    /// [`hand`]: palm, wrist stub, five fingers of three phalanges.
    Hand,
    /// [`octopus`]: a mantle and `arms` arms in rotational symmetry.
    Octopus {
        /// Number of arms (clamped to 1..=12; 2..=8 are tested).
        arms: u32,
    },
}

impl CreatureKind {
    /// One of each kind (the octopus with 8 arms), for tests that loop
    /// over all creatures.
    ///
    /// ```
    /// use reebrig::shapes::{creature, CreatureKind, CreatureParams};
    /// for kind in CreatureKind::ALL {
    ///     let c = creature(kind, &CreatureParams { resolution: 32, ..Default::default() });
    ///     assert_eq!(c.mesh.genus(), Some(0));
    /// }
    /// ```
    pub const ALL: [CreatureKind; 4] = [
        CreatureKind::Quadruped,
        CreatureKind::Biped,
        CreatureKind::Hand,
        CreatureKind::Octopus { arms: 8 },
    ];
}

/// Shape and meshing parameters shared by all creatures. Out-of-range
/// values are clamped (documented per field), never rejected.
#[derive(Clone, Debug, PartialEq)]
pub struct CreatureParams {
    /// Grid cells along the longest side of the bounding box; clamped to
    /// 16..=512 and raised so that the thinnest limb is at least 1.75 cells
    /// in radius. Vertices grow as its square (64: about 3000 to 5000).
    /// Default: 64.
    pub resolution: u32,
    /// Uniform scale of every length (positions, radii, blend); a
    /// non-positive or non-finite value means 1. Default: 1.0.
    pub scale: f64,
    /// Multiplier of the limb lengths (legs, arms, fingers, tentacles);
    /// clamped to 0.6..=1.6. Default: 1.0.
    pub limb_length: f64,
    /// Multiplier of the limb radii; clamped to 0.75..=1.3.
    /// Default: 1.0.
    pub limb_thickness: f64,
    /// Smooth-union blend radius before `scale` (0 = plain union, larger =
    /// fuller joints and armpits); clamped to 0..=0.08. Default: 0.04.
    pub blend: f64,
    /// Whether the quadruped has a tail (other creatures ignore it).
    /// Default: true.
    pub tail: bool,
}

impl Default for CreatureParams {
    fn default() -> Self {
        CreatureParams {
            resolution: 64,
            scale: 1.0,
            limb_length: 1.0,
            limb_thickness: 1.0,
            blend: 0.04,
            tail: true,
        }
    }
}

/// `x` clamped to `lo..=hi`, or `fallback` when it is not finite.
fn clamp_or(x: f64, lo: f64, hi: f64, fallback: f64) -> f64 {
    if x.is_finite() {
        x.clamp(lo, hi)
    } else {
        fallback
    }
}

impl CreatureParams {
    /// The parameters brought into the ranges the generators are built
    /// for (non-finite values take the defaults).
    fn clamped(&self) -> CreatureParams {
        CreatureParams {
            resolution: self.resolution.clamp(16, 512),
            scale: if self.scale.is_finite() && self.scale > 0.0 {
                self.scale
            } else {
                1.0
            },
            limb_length: clamp_or(self.limb_length, 0.6, 1.6, 1.0),
            limb_thickness: clamp_or(self.limb_thickness, 0.75, 1.3, 1.0),
            blend: clamp_or(self.blend, 0.0, 0.08, 0.04),
            tail: self.tail,
        }
    }
}

/// A procedural creature: its closed genus-0 surface and its true
/// skeleton.
#[derive(Clone, Debug)]
pub struct Creature {
    /// What was built.
    pub kind: CreatureKind,
    /// The surface: closed, outward-oriented, one component, genus 0.
    pub mesh: ManifoldMesh,
    /// The skeleton the surface was built around.
    pub skeleton: TrueSkeleton,
    /// Edge length of the meshing grid's cells (the mesh's accuracy: every
    /// vertex lies within about one cell of the implicit surface).
    pub cell: f64,
    model: Model,
}

impl Creature {
    /// The implicit function the surface was meshed from, at `p`: negative
    /// inside, positive outside, 1-Lipschitz and close to the signed
    /// distance.
    ///
    /// ```
    /// let c = reebrig::shapes::quadruped(&Default::default());
    /// assert!(c.implicit(c.skeleton.joints[0]) < 0.0);
    /// assert!(c.implicit([10.0, 0.0, 0.0]) > 9.0);
    /// ```
    pub fn implicit(&self, p: [f64; 3]) -> f64 {
        self.model.eval(p)
    }

    /// One mesh vertex per leaf joint (same order as
    /// [`TrueSkeleton::leaves`]): the vertex farthest along the leaf's bone
    /// direction among those within two radii of the leaf: the tip of the
    /// limb, a natural feature point for the harmonic field.
    ///
    /// ```
    /// let c = reebrig::shapes::octopus(5, &Default::default());
    /// assert_eq!(c.tip_vertices().len(), 6); // 5 arm tips and the head
    /// ```
    pub fn tip_vertices(&self) -> Vec<VertexId> {
        let s = &self.skeleton;
        s.leaves()
            .into_iter()
            .map(|leaf| {
                let j = s.joints[leaf];
                let dir = match s.parents[leaf] {
                    Some(p) => vec3::sub(j, s.joints[p]),
                    None => [0.0, 1.0, 0.0],
                };
                let reach = 2.0 * s.radii[leaf] + 2.0 * self.cell;
                let mut best: Option<(f64, usize)> = None;
                let mut nearest = (f64::INFINITY, 0usize);
                for (v, &p) in self.mesh.positions().iter().enumerate() {
                    let d = vec3::dist(p, j);
                    if d < nearest.0 {
                        nearest = (d, v);
                    }
                    if d <= reach {
                        let t = vec3::dot(vec3::sub(p, j), dir);
                        if best.is_none_or(|(b, _)| t > b) {
                            best = Some((t, v));
                        }
                    }
                }
                VertexId(best.map_or(nearest.1, |(_, v)| v) as u32)
            })
            .collect()
    }
}

/// Collects joints and capsules, then meshes them.
struct Builder {
    skeleton: TrueSkeleton,
    prims: Vec<Prim>,
}

impl Builder {
    fn new(root: &str, pos: [f64; 3], radius: f64) -> Builder {
        Builder {
            skeleton: TrueSkeleton {
                joints: vec![pos],
                parents: vec![None],
                names: vec![root.to_string()],
                radii: vec![radius],
            },
            prims: Vec::new(),
        }
    }

    /// Adds a joint; with `from_radius`, also the capsule from the parent
    /// (radius `from_radius` there) to the joint (radius `radius`).
    fn joint(
        &mut self,
        name: &str,
        pos: [f64; 3],
        parent: usize,
        radius: f64,
        from_radius: Option<f64>,
    ) -> usize {
        let s = &mut self.skeleton;
        if let Some(r0) = from_radius {
            self.prims
                .push(Prim::capsule(s.joints[parent], pos, r0, radius));
        }
        s.joints.push(pos);
        s.parents.push(Some(parent));
        s.names.push(name.to_string());
        s.radii.push(radius);
        s.joints.len() - 1
    }

    /// A chain of joints from `parent`, each with a capsule from the
    /// previous one; the first capsule starts with `start_radius`.
    fn chain(
        &mut self,
        parent: usize,
        start_radius: Option<f64>,
        links: &[(String, [f64; 3], f64)],
    ) -> usize {
        let mut prev = parent;
        let mut r_prev = start_radius;
        for (name, pos, r) in links {
            prev = self.joint(name, *pos, prev, *r, r_prev);
            r_prev = Some(*r);
        }
        prev
    }

    fn finish(self, kind: CreatureKind, params: &CreatureParams, mirror_z: bool) -> Creature {
        let s = params.scale;
        let mut skeleton = self.skeleton;
        for j in &mut skeleton.joints {
            *j = vec3::scale(*j, s);
        }
        for r in &mut skeleton.radii {
            *r *= s;
        }
        let prims: Vec<Prim> = self.prims.iter().map(|p| scale_prim(p, s)).collect();
        let model = Model {
            prims,
            blend: params.blend * s,
            mirror_z,
        };
        // Thinnest capsule radius and the longest side set the resolution.
        let r_min = model
            .prims
            .iter()
            .map(|p| match *p {
                Prim::Capsule { ra, rb, .. } => ra.min(rb),
                Prim::Ball { r, .. } => r,
                Prim::Torus { minor, .. } => minor,
                Prim::RoundBox { half, r, .. } => r + half[0].min(half[1]).min(half[2]),
            })
            .fold(f64::INFINITY, f64::min);
        let (lo, hi) = crate::mesh::bounding_box(&skeleton.joints).expect("joints");
        let longest = (0..3)
            .map(|k| hi[k] - lo[k] + 4.0 * r_min)
            .fold(0.0, f64::max);
        let needed = (1.75 * longest / r_min).ceil() as u32;
        let resolution = params.resolution.max(needed.min(512));
        let meshed = mesh_implicit(&model, resolution);
        Creature {
            kind,
            mesh: meshed.mesh,
            skeleton,
            cell: meshed.cell,
            model,
        }
    }
}

fn scale_prim(p: &Prim, s: f64) -> Prim {
    let sc = |v: [f64; 3]| vec3::scale(v, s);
    match *p {
        Prim::Capsule { a, b, ra, rb } => Prim::Capsule {
            a: sc(a),
            b: sc(b),
            ra: ra * s,
            rb: rb * s,
        },
        Prim::Ball { c, r } => Prim::Ball { c: sc(c), r: r * s },
        Prim::Torus { c, major, minor } => Prim::Torus {
            c: sc(c),
            major: major * s,
            minor: minor * s,
        },
        Prim::RoundBox { c, half, r } => Prim::RoundBox {
            c: sc(c),
            half: sc(half),
            r: r * s,
        },
    }
}

fn side_name(s: f64) -> &'static str {
    if s < 0.0 { "left" } else { "right" }
}

/// Builds the creature of the given kind (dispatches to [`quadruped`],
/// [`biped`], [`hand`] or [`octopus`]).
///
/// ```
/// use reebrig::shapes::{creature, CreatureKind, CreatureParams};
/// let c = creature(CreatureKind::Octopus { arms: 4 }, &CreatureParams::default());
/// assert_eq!(c.kind, CreatureKind::Octopus { arms: 4 });
/// assert_eq!(c.mesh.genus(), Some(0));
/// ```
pub fn creature(kind: CreatureKind, params: &CreatureParams) -> Creature {
    match kind {
        CreatureKind::Quadruped => quadruped(params),
        CreatureKind::Biped => biped(params),
        CreatureKind::Hand => hand(params),
        CreatureKind::Octopus { arms } => octopus(arms, params),
    }
}

/// A four-legged animal standing on the plane y = 0, facing +X: body
/// along x (about 1.7 long from tail tip to snout), neck and head up
/// front, optional tail behind, legs down. Mirror-symmetric about z = 0.
///
/// Joints, in index order: `spine` (the root, mid-back), `pelvis`,
/// `chest`, `neck`, `head`, `snout`, `tail_base`, `tail_tip` (without a
/// tail these two are absent), then `back_left_hip`, `back_left_knee`,
/// `back_left_foot`, the same three for `back_right`, then
/// `front_left_shoulder`, `front_left_elbow`, `front_left_foot` and the
/// same for `front_right`. 20 joints (18 without tail); the hips hang
/// from the pelvis, the shoulders from the chest. Leaves: snout, tail tip,
/// four feet (the soles touch y = 0).
///
/// ```
/// use reebrig::shapes::{quadruped, CreatureParams};
/// let c = quadruped(&CreatureParams::default());
/// assert_eq!(c.skeleton.len(), 20);
/// assert_eq!(c.mesh.genus(), Some(0));
/// let foot = c.skeleton.index_of("front_left_foot").unwrap();
/// assert!(c.skeleton.joints[foot][2] < 0.0); // left is -z
/// ```
pub fn quadruped(params: &CreatureParams) -> Creature {
    let p = params.clamped();
    let (ll, lt) = (p.limb_length, p.limb_thickness);
    let rl = 0.07 * lt;
    let rk = 0.063 * lt;
    let rf = 0.058 * lt;
    let leg = 0.42 * ll;
    let foot_y = rf;
    let hip_y = foot_y + leg;
    let yb = hip_y + 0.05;
    let mut b = Builder::new("spine", [0.0, yb + 0.01, 0.0], 0.165);
    let pelvis = b.joint("pelvis", [-0.36, yb, 0.0], 0, 0.155, Some(0.165));
    let chest = b.joint("chest", [0.30, yb + 0.01, 0.0], 0, 0.17, Some(0.165));
    let neck = b.joint("neck", [0.46, yb + 0.14, 0.0], chest, 0.085, Some(0.10));
    let head = b.joint("head", [0.54, yb + 0.28, 0.0], neck, 0.11, Some(0.085));
    b.joint("snout", [0.74, yb + 0.24, 0.0], head, 0.065, Some(0.11));
    if p.tail {
        let rt = 0.07 * lt;
        let tb = b.joint("tail_base", [-0.52, yb + 0.05, 0.0], pelvis, rt, Some(0.1));
        b.joint(
            "tail_tip",
            [-0.80, yb + 0.17, 0.0],
            tb,
            0.055 * lt,
            Some(rt),
        );
    }
    for (end, x, top, mid, knee_dx) in [
        ("back", -0.36, "hip", "knee", 0.04),
        ("front", 0.30, "shoulder", "elbow", -0.03),
    ] {
        let parent = if end == "back" { pelvis } else { chest };
        for s in [-1.0, 1.0] {
            let side = side_name(s);
            let top_j = b.joint(
                &format!("{end}_{side}_{top}"),
                [x, yb - 0.06, s * 0.095],
                parent,
                rl,
                None,
            );
            b.chain(
                top_j,
                Some(rl),
                &[
                    (
                        format!("{end}_{side}_{mid}"),
                        [x + knee_dx, foot_y + 0.5 * leg, s * 0.11],
                        rk,
                    ),
                    (
                        format!("{end}_{side}_foot"),
                        [x + 0.02, foot_y, s * 0.12],
                        rf,
                    ),
                ],
            );
        }
    }
    b.finish(CreatureKind::Quadruped, &p, true)
}

/// A two-legged figure standing on y = 0, facing +X, arms down at 35
/// degrees (an "A pose"), about 1.3 tall. Mirror-symmetric about z = 0.
///
/// Joints (root first): `pelvis`, `spine`, `chest`, `neck`, `head`,
/// `head_top`, then per side (`left` then `right`)
/// `{side}_{shoulder,elbow,wrist,hand}`, then per side
/// `{side}_{hip,knee,ankle,toe}`. 22 joints.
///
/// ```
/// use reebrig::shapes::{biped, CreatureParams};
/// let c = biped(&CreatureParams::default());
/// assert_eq!(c.skeleton.len(), 22);
/// assert_eq!(c.skeleton.leaves().len(), 5); // head top, hands, toes
/// ```
pub fn biped(params: &CreatureParams) -> Creature {
    let p = params.clamped();
    let (ll, lt) = (p.limb_length, p.limb_thickness);
    let ankle_y = 0.07;
    let leg = 0.5 * ll;
    let hip_y = ankle_y + leg;
    let mut b = Builder::new("pelvis", [0.0, hip_y + 0.03, 0.0], 0.12);
    let spine = b.joint("spine", [0.0, hip_y + 0.18, 0.0], 0, 0.11, Some(0.12));
    let chest = b.joint("chest", [0.0, hip_y + 0.33, 0.0], spine, 0.13, Some(0.11));
    let neck = b.joint("neck", [0.0, hip_y + 0.47, 0.0], chest, 0.055, Some(0.07));
    let head = b.joint("head", [0.01, hip_y + 0.57, 0.0], neck, 0.095, Some(0.055));
    b.joint(
        "head_top",
        [0.01, hip_y + 0.66, 0.0],
        head,
        0.08,
        Some(0.095),
    );
    let (down, out) = (35f64.to_radians().sin(), 35f64.to_radians().cos());
    for s in [-1.0, 1.0] {
        let side = side_name(s);
        let sh = [0.0, hip_y + 0.38, s * 0.14];
        let dir = [0.0, -down, s * out];
        let at = |from: [f64; 3], len: f64| vec3::add(from, vec3::scale(dir, len * ll));
        let el = at(sh, 0.22);
        let wr = at(el, 0.20);
        let ha = at(wr, 0.09);
        let sj = b.joint(
            &format!("{side}_shoulder"),
            sh,
            chest,
            0.058 * lt,
            Some(0.1),
        );
        b.chain(
            sj,
            Some(0.058 * lt),
            &[
                (format!("{side}_elbow"), el, 0.052 * lt),
                (format!("{side}_wrist"), wr, 0.046 * lt),
                (format!("{side}_hand"), ha, 0.05 * lt),
            ],
        );
    }
    for s in [-1.0, 1.0] {
        let side = side_name(s);
        let hip = b.joint(
            &format!("{side}_hip"),
            [0.0, hip_y, s * 0.085],
            0,
            0.07 * lt,
            Some(0.1),
        );
        b.chain(
            hip,
            Some(0.07 * lt),
            &[
                (
                    format!("{side}_knee"),
                    [0.015, ankle_y + 0.5 * leg, s * 0.1],
                    0.058 * lt,
                ),
                (format!("{side}_ankle"), [0.0, ankle_y, s * 0.11], 0.05 * lt),
                (format!("{side}_toe"), [0.12, 0.05, s * 0.115], 0.045 * lt),
            ],
        );
    }
    b.finish(CreatureKind::Biped, &p, true)
}

/// An open hand: a rounded-box palm centred at the origin (normal along
/// z), fingers pointing +Y and fanned out, the thumb towards +X, a wrist
/// stub towards -Y; about 1.1 tall. Every bone lies in the plane z = 0 and
/// the hand is exactly symmetric about it (a right hand with its palm
/// towards +z, or a left hand with its palm towards -z); it has no
/// left/right twins.
///
/// Joints (root first): `palm`, `wrist` (the stub's end), then
/// `thumb_{cmc,mcp,ip,tip}`, then for `index`, `middle`, `ring`, `pinky`:
/// `{finger}_{mcp,pip,dip,tip}`. 22 joints, 6 leaves.
///
/// ```
/// use reebrig::shapes::{hand, CreatureParams};
/// let c = hand(&CreatureParams::default());
/// assert_eq!(c.skeleton.len(), 22);
/// assert_eq!(c.mesh.genus(), Some(0));
/// ```
pub fn hand(params: &CreatureParams) -> Creature {
    let p = params.clamped();
    let (ll, lt) = (p.limb_length, p.limb_thickness);
    let mut b = Builder::new("palm", [0.0, 0.0, 0.0], 0.08);
    b.prims.push(Prim::RoundBox {
        c: [0.0, 0.0, 0.0],
        half: [0.15, 0.16, 0.03],
        r: 0.05,
    });
    b.joint("wrist", [0.0, -0.36, 0.0], 0, 0.1, Some(0.1));
    // Thumb: from inside the palm out towards +X, bending up.
    let cmc = [0.12, -0.1, 0.0];
    let step = |from: [f64; 3], len: f64, deg: f64| {
        let a = deg.to_radians();
        vec3::add(from, vec3::scale([a.cos(), a.sin(), 0.0], len * ll))
    };
    let mcp = step(cmc, 0.14, 40.0);
    let ip = step(mcp, 0.11, 53.0);
    let tip = step(ip, 0.09, 63.0);
    let tc = b.joint("thumb_cmc", cmc, 0, 0.05 * lt, None);
    b.chain(
        tc,
        Some(0.05 * lt),
        &[
            ("thumb_mcp".to_string(), mcp, 0.046 * lt),
            ("thumb_ip".to_string(), ip, 0.041 * lt),
            ("thumb_tip".to_string(), tip, 0.037 * lt),
        ],
    );
    for (name, x, len) in [
        ("index", 0.15, 0.34),
        ("middle", 0.05, 0.38),
        ("ring", -0.05, 0.36),
        ("pinky", -0.15, 0.29),
    ] {
        let a = (x / 0.15 * 14.0f64).to_radians();
        let dir = [a.sin(), a.cos(), 0.0];
        let base = [x, 0.19, 0.0];
        let at = |t: f64| vec3::add(base, vec3::scale(dir, t * len * ll));
        let m = b.joint(&format!("{name}_mcp"), base, 0, 0.044 * lt, None);
        b.chain(
            m,
            Some(0.044 * lt),
            &[
                (format!("{name}_pip"), at(0.45), 0.041 * lt),
                (format!("{name}_dip"), at(0.77), 0.038 * lt),
                (format!("{name}_tip"), at(1.0), 0.035 * lt),
            ],
        );
    }
    b.finish(CreatureKind::Hand, &p, true)
}

/// An octopus: a mantle (`body` at the centre, `head` on top) on `arms`
/// arms (clamped to 1..=12) spreading out and down in rotational symmetry
/// about the y axis, arm `i` at angle `2 pi i / arms` from +X towards +Z;
/// about 1.7 across. Mirror-symmetric about z = 0 too.
///
/// Joints (root first): `body`, `head`, then per arm `i`:
/// `arm{i}_base`, `arm{i}_1`, `arm{i}_2`, `arm{i}_tip`. `2 + 4 arms`
/// joints.
///
/// ```
/// use reebrig::shapes::{octopus, CreatureParams};
/// let c = octopus(8, &CreatureParams::default());
/// assert_eq!(c.skeleton.len(), 34);
/// assert_eq!(c.mesh.genus(), Some(0));
/// ```
pub fn octopus(arms: u32, params: &CreatureParams) -> Creature {
    let p = params.clamped();
    let arms = arms.clamp(1, 12);
    let (ll, lt) = (p.limb_length, p.limb_thickness);
    let mut b = Builder::new("body", [0.0, 0.42, 0.0], 0.21);
    b.joint("head", [0.0, 0.78, 0.0], 0, 0.17, Some(0.21));
    for i in 0..arms {
        let phi = std::f64::consts::TAU * i as f64 / arms as f64;
        let (c, s) = (phi.cos(), phi.sin());
        let at = |radial: f64, y: f64| [radial * c, y, radial * s];
        let base = b.joint(&format!("arm{i}_base"), at(0.1, 0.36), 0, 0.085 * lt, None);
        b.chain(
            base,
            Some(0.085 * lt),
            &[
                (format!("arm{i}_1"), at(0.1 + 0.2 * ll, 0.2), 0.075 * lt),
                (format!("arm{i}_2"), at(0.1 + 0.45 * ll, 0.1), 0.064 * lt),
                (format!("arm{i}_tip"), at(0.1 + 0.7 * ll, 0.13), 0.056 * lt),
            ],
        );
    }
    b.finish(CreatureKind::Octopus { arms }, &p, true)
}

/// The README's demo character: a friendly quadruped (tail up, default
/// proportions) meshed at resolution 128.
///
/// ```
/// let c = reebrig::shapes::demo();
/// assert!(c.mesh.num_vertices() > 10_000 && c.mesh.num_vertices() < 20_000);
/// assert_eq!(c.mesh.genus(), Some(0));
/// ```
pub fn demo() -> Creature {
    quadruped(&CreatureParams {
        resolution: 128,
        ..CreatureParams::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::testutil::*;

    fn defaults() -> Vec<Creature> {
        let p = CreatureParams::default();
        vec![quadruped(&p), biped(&p), hand(&p), octopus(5, &p)]
    }

    /// Parameter variations at the ends of the documented ranges.
    fn variations() -> Vec<Creature> {
        let d = CreatureParams::default();
        let mut out = Vec::new();
        for p in [
            CreatureParams {
                limb_length: 0.6,
                ..d.clone()
            },
            CreatureParams {
                limb_length: 1.6,
                ..d.clone()
            },
            CreatureParams {
                limb_thickness: 0.75,
                ..d.clone()
            },
            CreatureParams {
                limb_thickness: 1.3,
                ..d.clone()
            },
            CreatureParams {
                blend: 0.0,
                tail: false,
                ..d.clone()
            },
            CreatureParams {
                blend: 0.08,
                ..d.clone()
            },
            CreatureParams {
                resolution: 16,
                ..d.clone()
            },
            CreatureParams {
                resolution: 90,
                scale: 3.0,
                ..d.clone()
            },
        ] {
            for kind in [
                CreatureKind::Quadruped,
                CreatureKind::Biped,
                CreatureKind::Hand,
                CreatureKind::Octopus { arms: 8 },
            ] {
                out.push(creature(kind, &p));
            }
        }
        out
    }

    fn check_surface(c: &Creature) {
        let m = &c.mesh;
        let what = format!("{:?} cell {}", c.kind, c.cell);
        assert!(m.is_closed(), "{what}");
        assert_eq!(m.components().len(), 1, "{what}");
        assert_eq!(m.genus(), Some(0), "{what}");
        assert!(volume(m) > 0.0, "{what}");
    }

    fn check_joints_inside(c: &Creature) {
        let s = &c.skeleton;
        let longest = longest_edge(&c.mesh);
        for (i, &j) in s.joints.iter().enumerate() {
            let w = crate::mesh::winding_number(c.mesh.positions(), c.mesh.faces(), j);
            assert!(
                (w - 1.0).abs() < 1e-6,
                "{:?} {}: winding {w}",
                c.kind,
                s.names[i]
            );
            let depth = distance_to_surface(&c.mesh, j, longest);
            assert!(
                depth >= 0.5 * s.radii[i],
                "{:?} {}: depth {depth} radius {}",
                c.kind,
                s.names[i],
                s.radii[i]
            );
        }
    }

    #[test]
    fn default_creatures_are_closed_outward_spheres_around_their_joints() {
        for c in defaults() {
            check_surface(&c);
            check_joints_inside(&c);
            // Every face points outwards: its normal agrees with the
            // gradient of the implicit function (no fold-overs).
            let pos = c.mesh.positions();
            for t in c.mesh.faces() {
                let [a, b, q] = t.map(|i| pos[i as usize]);
                let n = vec3::cross(vec3::sub(b, a), vec3::sub(q, a));
                assert!(vec3::norm(n) > 0.0, "{:?}: zero-area face", c.kind);
                let m = vec3::scale(vec3::add(vec3::add(a, b), q), 1.0 / 3.0);
                let e = 1e-4 * c.cell;
                let g = [0, 1, 2].map(|k| {
                    let (mut lo, mut hi) = (m, m);
                    lo[k] -= e;
                    hi[k] += e;
                    c.implicit(hi) - c.implicit(lo)
                });
                assert!(
                    vec3::dot(n, g) > 0.0,
                    "{:?}: face {t:?} points inwards",
                    c.kind
                );
            }
            // Within 1.5 cells of the zero set (certified), and |f| small.
            assert_eq!(
                vertices_off_zero_set(&c.mesh, |p| c.implicit(p), 1.5 * c.cell),
                0
            );
            for &p in c.mesh.positions() {
                assert!(c.implicit(p).abs() < 0.5 * c.cell, "{:?} {p:?}", c.kind);
            }
        }
    }

    #[test]
    fn varied_creatures_stay_genus_zero_with_joints_inside() {
        for c in variations() {
            check_surface(&c);
            check_joints_inside(&c);
        }
    }

    #[test]
    fn octopus_arm_counts() {
        for arms in 2..=8 {
            let c = octopus(arms, &CreatureParams::default());
            check_surface(&c);
            assert_eq!(c.skeleton.leaves().len(), arms as usize + 1);
        }
    }

    #[test]
    fn mesh_volume_matches_a_voxel_count_of_the_solid() {
        for c in defaults() {
            let (lo, hi) = crate::mesh::bounding_box(c.mesh.positions()).unwrap();
            let lo = lo.map(|x| x - 0.05);
            let hi = hi.map(|x| x + 0.05);
            let reference = solid_volume(|p| c.implicit(p), lo, hi, 0.75 * c.cell);
            let v = volume(&c.mesh);
            assert!(
                (v - reference).abs() < 0.03 * reference,
                "{:?}: {v} vs {reference}",
                c.kind
            );
        }
    }

    #[test]
    fn skeletons_are_well_formed_trees() {
        for c in defaults() {
            let s = &c.skeleton;
            let n = s.len();
            assert!(n > 1);
            assert_eq!(s.parents.len(), n);
            assert_eq!(s.names.len(), n);
            assert_eq!(s.radii.len(), n);
            assert_eq!(s.parents[0], None);
            for i in 1..n {
                assert!(s.parents[i].is_some_and(|p| p < i), "{}", s.names[i]);
                assert!(s.radii[i] > 0.0);
            }
            let mut names = s.names.clone();
            names.sort();
            names.dedup();
            assert_eq!(names.len(), n, "names must be unique");
            // Every bone is inside the surface: sample it.
            for [a, b] in s.bones() {
                for t in [0.25, 0.5, 0.75] {
                    let p = vec3::lerp(s.joints[a], s.joints[b], t);
                    assert!(c.implicit(p) < 0.0, "{:?} bone {}", c.kind, s.names[b]);
                }
            }
        }
    }

    #[test]
    fn leaves_and_twins_match_the_docs() {
        let d = CreatureParams::default();
        let q = quadruped(&d);
        assert_eq!(q.skeleton.leaves().len(), 6);
        assert_eq!(q.skeleton.twins().len(), 6);
        let no_tail = quadruped(&CreatureParams {
            tail: false,
            ..d.clone()
        });
        assert_eq!(no_tail.skeleton.len(), 18);
        assert_eq!(no_tail.skeleton.leaves().len(), 5);
        let b = biped(&d);
        assert_eq!(b.skeleton.twins().len(), 8);
        let h = hand(&d);
        assert_eq!(h.skeleton.twins().len(), 0);
        assert_eq!(h.skeleton.leaves().len(), 6);
    }

    #[test]
    fn frame_is_y_up_facing_plus_x_standing_on_the_ground() {
        let d = CreatureParams::default();
        for c in [quadruped(&d), biped(&d)] {
            let s = &c.skeleton;
            let (lo, _) = crate::mesh::bounding_box(c.mesh.positions()).unwrap();
            assert!(
                lo[1].abs() < c.cell,
                "{:?} stands on y = 0: {}",
                c.kind,
                lo[1]
            );
            let head = s.index_of("head").unwrap();
            let pelvis = s.index_of("pelvis").unwrap();
            assert!(s.joints[head][1] > s.joints[pelvis][1]);
            let toe_or_snout = s.index_of("snout").or(s.index_of("left_toe")).unwrap();
            let heel_or_tail = s.index_of("tail_tip").or(s.index_of("left_ankle")).unwrap();
            assert!(
                s.joints[toe_or_snout][0] > s.joints[heel_or_tail][0],
                "faces +x"
            );
        }
    }

    #[test]
    fn twins_are_exact_mirror_images_and_axis_joints_lie_on_the_plane() {
        for c in [
            quadruped(&CreatureParams::default()),
            biped(&CreatureParams::default()),
        ] {
            let s = &c.skeleton;
            let twins = s.twins();
            for &(l, r) in &twins {
                let (a, b) = (s.joints[l], s.joints[r]);
                assert_eq!([a[0], a[1], -a[2]], b);
                assert!(a[2] < 0.0, "left is -z: {}", s.names[l]);
                assert_eq!(s.radii[l], s.radii[r]);
            }
            for i in 0..s.len() {
                if !s.names[i].contains("left") && !s.names[i].contains("right") {
                    assert_eq!(s.joints[i][2], 0.0, "{}", s.names[i]);
                }
            }
        }
    }

    #[test]
    fn mirror_symmetric_meshes_map_onto_themselves() {
        for c in [
            quadruped(&CreatureParams::default()),
            biped(&CreatureParams::default()),
            octopus(6, &CreatureParams::default()),
            hand(&CreatureParams::default()),
        ] {
            let pts = c.mesh.positions();
            let hash = PointHash::new(pts, c.cell);
            let mut worst = 0.0f64;
            let mut far = 0;
            for p in pts {
                let d = hash
                    .nearest_within_cell([p[0], p[1], -p[2]])
                    .unwrap_or(f64::INFINITY);
                worst = worst.max(d);
                far += (d != 0.0) as usize;
            }
            eprintln!("{:?}: worst {worst}, {far} of {} off", c.kind, pts.len());
            assert_eq!(far, 0, "{:?}: the mirror image is exact", c.kind);
            // The connectivity is symmetric too: mirrored faces are faces.
            let index: std::collections::HashMap<[u64; 3], usize> = pts
                .iter()
                .enumerate()
                .map(|(i, p)| (p.map(|x| (x + 0.0).to_bits()), i))
                .collect();
            let mirror = |i: u32| {
                let p = pts[i as usize];
                index[&[p[0], p[1], -p[2]].map(|x| (x + 0.0).to_bits())] as u32
            };
            let mut faces: Vec<[u32; 3]> = c.mesh.faces().iter().map(|t| rotate_min(*t)).collect();
            faces.sort();
            for t in c.mesh.faces() {
                // Mirroring reverses the orientation.
                let m = rotate_min([mirror(t[0]), mirror(t[2]), mirror(t[1])]);
                assert!(faces.binary_search(&m).is_ok(), "{:?}: face {t:?}", c.kind);
            }
        }
    }

    fn rotate_min(t: [u32; 3]) -> [u32; 3] {
        let k = (0..3).min_by_key(|&k| t[k]).unwrap();
        [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
    }

    #[test]
    fn octopus_has_rotational_symmetry_up_to_the_grid() {
        let arms = 5;
        let c = octopus(arms, &CreatureParams::default());
        let (sn, cs) = (std::f64::consts::TAU / arms as f64).sin_cos();
        let rot = |p: [f64; 3]| [cs * p[0] - sn * p[2], p[1], sn * p[0] + cs * p[2]];
        // Joints map onto joints exactly (up to rounding)...
        let s = &c.skeleton;
        for i in 0..arms {
            for part in ["base", "1", "2", "tip"] {
                let a = s.index_of(&format!("arm{i}_{part}")).unwrap();
                let b = s
                    .index_of(&format!("arm{}_{part}", (i + 1) % arms))
                    .unwrap();
                assert!(vec3::dist(rot(s.joints[a]), s.joints[b]) < 1e-12);
            }
        }
        // ...and the rotated surface stays within a cell of the surface.
        let far = c
            .mesh
            .positions()
            .iter()
            .filter(|&&p| c.implicit(rot(p)).abs() > c.cell)
            .count();
        assert_eq!(far, 0);
    }

    #[test]
    fn builds_are_deterministic() {
        let p = CreatureParams::default();
        for kind in [
            CreatureKind::Quadruped,
            CreatureKind::Hand,
            CreatureKind::Octopus { arms: 3 },
        ] {
            let (a, b) = (creature(kind, &p), creature(kind, &p));
            assert_eq!(a.mesh.positions(), b.mesh.positions());
            assert_eq!(a.mesh.faces(), b.mesh.faces());
            assert_eq!(a.skeleton, b.skeleton);
        }
    }

    #[test]
    fn scale_scales_everything() {
        let p = CreatureParams::default();
        let a = biped(&p);
        let b = biped(&CreatureParams { scale: 2.0, ..p });
        assert_eq!(a.mesh.faces(), b.mesh.faces());
        for (x, y) in a.mesh.positions().iter().zip(b.mesh.positions()) {
            assert!(vec3::dist(vec3::scale(*x, 2.0), *y) < 1e-9);
        }
        for (x, y) in a.skeleton.joints.iter().zip(&b.skeleton.joints) {
            assert_eq!(vec3::scale(*x, 2.0), *y);
        }
        assert!((b.cell - 2.0 * a.cell).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_clamped_not_fatal() {
        let p = CreatureParams {
            resolution: 0,
            scale: f64::NAN,
            limb_length: f64::INFINITY,
            limb_thickness: -3.0,
            blend: f64::NAN,
            tail: true,
        };
        for kind in [CreatureKind::Quadruped, CreatureKind::Octopus { arms: 0 }] {
            let c = creature(kind, &p);
            check_surface(&c);
        }
        let c = octopus(1000, &CreatureParams::default());
        assert_eq!(c.kind, CreatureKind::Octopus { arms: 12 });
    }

    #[test]
    fn tip_vertices_are_at_the_limb_ends() {
        for c in defaults() {
            let s = &c.skeleton;
            let tips = c.tip_vertices();
            assert_eq!(tips.len(), s.leaves().len());
            for (&leaf, &v) in s.leaves().iter().zip(&tips) {
                let p = c.mesh.position(v);
                let d = vec3::dist(p, s.joints[leaf]);
                assert!(
                    (d - s.radii[leaf]).abs() < 1.5 * c.cell,
                    "{:?} {}: {d} vs radius {}",
                    c.kind,
                    s.names[leaf],
                    s.radii[leaf]
                );
                if let Some(par) = s.parents[leaf] {
                    let dir = vec3::sub(s.joints[leaf], s.joints[par]);
                    assert!(vec3::dot(vec3::sub(p, s.joints[leaf]), dir) > 0.0);
                }
            }
        }
    }

    #[test]
    fn distance_to_bones_brute_force() {
        let c = hand(&CreatureParams::default());
        let s = &c.skeleton;
        for &p in c.mesh.positions().iter().step_by(97) {
            let mut best = f64::INFINITY;
            for [a, b] in s.bones() {
                for t in 0..=1000 {
                    let q = vec3::lerp(s.joints[a], s.joints[b], t as f64 / 1000.0);
                    best = best.min(vec3::dist(p, q));
                }
            }
            let d = s.distance_to_bones(p);
            assert!(d <= best + 1e-12 && best - d < 1e-3, "{d} vs {best}");
        }
    }

    /// End to end with the next stages: a harmonic field pinned at the
    /// limb tips (0 at the source tip, the distance from it at the others)
    /// has exactly one minimum and one maximum per other tip, and its Reeb
    /// graph is a tree with one leaf per limb: what the skeleton stages
    /// expect of these creatures.
    #[test]
    fn harmonic_field_from_the_tips_has_one_branch_per_limb() {
        use crate::field::critical::{classify_all, count};
        use crate::field::harmonic::{HarmonicOptions, harmonic_field};
        use crate::reeb::reeb_graph;
        for c in defaults() {
            let s = &c.skeleton;
            let tips = c.tip_vertices();
            let source_name = match c.kind {
                CreatureKind::Quadruped => "snout",
                CreatureKind::Biped => "head_top",
                CreatureKind::Hand => "wrist",
                CreatureKind::Octopus { .. } => "head",
            };
            let leaves = s.leaves();
            let si = leaves
                .iter()
                .position(|&l| s.names[l] == source_name)
                .unwrap();
            let src = c.mesh.position(tips[si]);
            let cons: Vec<(VertexId, f64)> = tips
                .iter()
                .map(|&v| (v, vec3::dist(c.mesh.position(v), src)))
                .collect();
            let f = harmonic_field(&c.mesh, &cons, &HarmonicOptions::default()).unwrap();
            let counts = count(&classify_all(&c.mesh, &f));
            assert_eq!(counts.minima, 1, "{:?}", c.kind);
            assert_eq!(counts.maxima, leaves.len() - 1, "{:?}", c.kind);
            let g = reeb_graph(&c.mesh, &f).unwrap();
            assert_eq!(g.loops(), 0, "{:?}", c.kind);
            let ends = g.degrees().iter().filter(|d| d[0] + d[1] == 1).count();
            assert_eq!(ends, leaves.len(), "{:?}", c.kind);
        }
    }

    #[test]
    #[ignore = "prints how the default rig pipeline does on the creatures"]
    fn rig_preview() {
        use crate::rig::{RigOptions, rig};
        let d = CreatureParams::default();
        for c in [quadruped(&d), biped(&d), hand(&d), octopus(8, &d), demo()] {
            let (p, f) = c.mesh.clone().into_parts();
            let raw = crate::mesh::RawMesh {
                positions: p,
                faces: f,
                non_triangle_faces: 0,
            };
            let t = std::time::Instant::now();
            let r = match rig(&raw, &RigOptions::default(), &mut |_| {}) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("{:?}: rig failed: {e}", c.kind);
                    continue;
                }
            };
            let secs = t.elapsed().as_secs_f64();
            let ours: Vec<[f64; 3]> = r.skeleton().joints().iter().map(|j| j.position).collect();
            let s = &c.skeleton;
            // Chamfer: our joints to the true bones, true bone samples to
            // our joints; over the bounding-box diagonal.
            let to_true =
                ours.iter().map(|&p| s.distance_to_bones(p)).sum::<f64>() / ours.len() as f64;
            let mut samples = Vec::new();
            for [a, b] in s.bones() {
                for k in 0..=10 {
                    samples.push(vec3::lerp(s.joints[a], s.joints[b], k as f64 / 10.0));
                }
            }
            let to_ours = samples
                .iter()
                .map(|&q| {
                    ours.iter()
                        .map(|&p| vec3::dist(p, q))
                        .fold(f64::INFINITY, f64::min)
                })
                .sum::<f64>()
                / samples.len() as f64;
            let diag = c.mesh.diagonal();
            let twins = r
                .skeleton()
                .joints()
                .iter()
                .filter(|j| j.twin.is_some())
                .count();
            eprintln!(
                "| {:?} | {} | {} | {} | {:.1} % | {:.1} % | {twins} | {secs:.2} |",
                c.kind,
                c.mesh.num_vertices(),
                ours.len(),
                r.skeleton().leaves().len(),
                100.0 * to_true / diag,
                100.0 * to_ours / diag,
            );
        }
    }

    #[test]
    #[ignore = "writes OBJ files to /tmp/reebrig-shapes for looking at"]
    fn dump_obj() {
        use std::io::Write;
        let dir = std::path::Path::new("/tmp/reebrig-shapes");
        std::fs::create_dir_all(dir).unwrap();
        let p = CreatureParams::default();
        for (name, c) in [
            ("quadruped", demo()),
            ("biped", biped(&p)),
            ("hand", hand(&p)),
            ("octopus", octopus(8, &p)),
        ] {
            let mut f = std::fs::File::create(dir.join(format!("{name}.obj"))).unwrap();
            for v in c.mesh.positions() {
                writeln!(f, "v {} {} {}", v[0], v[1], v[2]).unwrap();
            }
            for t in c.mesh.faces() {
                writeln!(f, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1).unwrap();
            }
            let mut j = std::fs::File::create(dir.join(format!("{name}.joints"))).unwrap();
            for (i, q) in c.skeleton.joints.iter().enumerate() {
                let par = c.skeleton.parents[i].map_or(-1, |x| x as i64);
                writeln!(j, "{} {} {} {par}", q[0], q[1], q[2]).unwrap();
            }
        }
    }

    /// CPU time of this thread in seconds (Linux; 0 elsewhere): wall
    /// time is meaningless on a shared machine.
    fn thread_cpu() -> f64 {
        let s = std::fs::read_to_string("/proc/thread-self/stat").unwrap_or_default();
        let after = s.rsplit(')').next().unwrap_or("");
        let f: Vec<&str> = after.split_whitespace().collect();
        let tick = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
        // Fields 14 and 15 (utime, stime) are 11 and 12 after the name.
        (tick(11) + tick(12)) / 100.0
    }

    #[test]
    #[ignore = "prints sizes and CPU times; run with --ignored --nocapture"]
    fn stats() {
        let n = 10;
        let mut rows: Vec<(String, Box<dyn Fn() -> ManifoldMesh>)> = vec![
            (
                "quadruped".into(),
                Box::new(move || quadruped(&CreatureParams::default()).mesh),
            ),
            (
                "biped".into(),
                Box::new(move || biped(&CreatureParams::default()).mesh),
            ),
            (
                "hand".into(),
                Box::new(move || hand(&CreatureParams::default()).mesh),
            ),
            (
                "octopus(8)".into(),
                Box::new(move || octopus(8, &CreatureParams::default()).mesh),
            ),
            ("demo".into(), Box::new(|| demo().mesh)),
        ];
        for g in [0u32, 1, 3, 5] {
            rows.push((
                format!("genus_surface({g}, 0)"),
                Box::new(move || crate::shapes::genus_surface(g, 0)),
            ));
        }
        rows.push((
            "sphere_with_holes(8, 3)".into(),
            Box::new(|| crate::shapes::sphere_with_holes(8, 3)),
        ));
        for (name, build) in rows {
            let t = thread_cpu();
            let mut m = build();
            for _ in 1..n {
                m = build();
            }
            let ms = (thread_cpu() - t) * 1000.0 / n as f64;
            // Triangle quality: smallest angle, share of obtuse triangles,
            // smallest area relative to the mean.
            let (mut min_angle, mut obtuse) = (180.0f64, 0usize);
            let (mut min_area, mut sum_area) = (f64::INFINITY, 0.0);
            for t in m.faces() {
                let p = t.map(|i| m.positions()[i as usize]);
                let e = vec3::cross(vec3::sub(p[1], p[0]), vec3::sub(p[2], p[0]));
                let area = 0.5 * vec3::norm(e);
                min_area = min_area.min(area);
                sum_area += area;
                let mut big = false;
                for k in 0..3 {
                    let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
                    let (u, v) = (vec3::sub(b, a), vec3::sub(c, a));
                    let cos = vec3::dot(u, v) / (vec3::norm(u) * vec3::norm(v));
                    let ang = cos.clamp(-1.0, 1.0).acos().to_degrees();
                    min_angle = min_angle.min(ang);
                    big |= ang > 90.0;
                }
                obtuse += big as usize;
            }
            let mean = sum_area / m.num_faces() as f64;
            eprintln!(
                "| {name} | {} | {} | {ms:.1} | {min_angle:.2} | {:.1} % | {:.2e} |",
                m.num_vertices(),
                m.num_faces(),
                100.0 * obtuse as f64 / m.num_faces() as f64,
                min_area / mean
            );
        }
    }
}
