//! Options shared by the commands that run the pipeline (`skeleton`, `rig`):
//! parsed by clap, validated into [`reebrig::rig::RigOptions`].

use crate::Failure;
use reebrig::embed::{RootChoice, Subdivide};
use reebrig::field::laplacian::LaplacianKind;
use reebrig::mesh::RawMesh;
use reebrig::morphology::{HeadChoice, NameStyle, Template};
use reebrig::proxy::{Pieces, ProxyPolicy};
use reebrig::rig::{Features, RigOptions, Source};
use std::path::{Path, PathBuf};

/// Pipeline options (field, simplification, embedding).
#[derive(clap::Args, Clone, Debug)]
pub struct PipelineArgs {
    /// The mesh file (OBJ, OFF, PLY, STL, glTF, GLB). Without it: the
    /// built-in demo creature.
    pub mesh: Option<PathBuf>,
    /// Feature points (the limb tips): `auto`, or a comma-separated list of
    /// vertex ids of the file, or of points `x:y:z`.
    #[arg(long, default_value = "auto")]
    pub features: String,
    /// The source (head): a vertex id, or a point `x:y:z`. Default: automatic.
    #[arg(long)]
    pub source: Option<String>,
    /// Laplacian of the harmonic field: `robust` (no spurious extremum) or `cotan`.
    #[arg(long, default_value = "robust")]
    pub laplacian: String,
    /// Remove branches lighter than this (0..1 of the field range), or `auto`.
    #[arg(long, default_value = "auto")]
    pub alpha: String,
    /// Merge saddles closer than this (0..1 of the field range): pairs of
    /// legs then hang from one joint and come out as twins.
    #[arg(long, default_value_t = 0.01)]
    pub beta: f64,
    /// Also merge two saddles whose arc is shorter in space than this many
    /// radii of the body between them (0: off).
    #[arg(long, default_value_t = 1.0)]
    pub spatial_beta: f64,
    /// Tip joints this far into their limb (fraction of the limb's range).
    #[arg(long, default_value_t = 0.05)]
    pub sigma: f64,
    /// Extra joints: `none`, `auto` (where the limbs bend, and until every
    /// bone is inside), `gamma=G`, `joints=N`, or `arcs=I,J,...`.
    #[arg(long, default_value = "none")]
    pub subdivide: String,
    /// Root joint: the joint nearest this point `x:y:z`. Default: the axis
    /// joint nearest the centre of mass.
    #[arg(long)]
    pub root: Option<String>,
    /// Build the skeleton on a watertight volumetric proxy: `auto` (when
    /// the mesh is not one clean closed manifold, or is above the vertex
    /// budget), `always` or `never`.
    #[arg(long, default_value = "auto")]
    pub proxy: String,
    /// Small separate pieces on the proxy path: `attach` (each follows the
    /// body surface nearest its centre, rigidly) or `ignore` (left out of
    /// the proxy, bound to the root).
    #[arg(long, default_value = "attach")]
    pub pieces: String,
    /// Proxy grid cells along the longest side (8..=1024).
    #[arg(long, default_value_t = reebrig::proxy::ProxyOptions::default().resolution)]
    pub proxy_resolution: u32,
    /// Vertex budget: a mesh with more vertices than this takes the proxy
    /// path (its skeleton is built on a proxy of at most about this many
    /// vertices, the weights transferred back); 0: no budget.
    #[arg(long, value_name = "VERTICES", default_value_t = reebrig::proxy::ProxyOptions::default().vertex_budget)]
    pub vertex_budget: usize,
    /// The head (the field's source, where the symmetry walk starts): a
    /// vertex id, or a point `x:y:z`. Default: found automatically.
    #[arg(long, conflicts_with = "source")]
    pub head: Option<String>,
    /// Template skeleton: `auto` (by class), `quadruped`, `biped` or `none`.
    #[arg(long, default_value = "auto")]
    pub template: String,
    /// Joint names: `semantic` (pelvis, hip.L, ...) or `mixamo` (bipeds:
    /// mixamorig:Hips, ...).
    #[arg(long, default_value = "semantic")]
    pub names: String,
}

fn point(s: &str) -> Option<[f64; 3]> {
    let v: Vec<f64> = s
        .split(':')
        .map(|x| x.trim().parse().ok())
        .collect::<Option<_>>()?;
    (v.len() == 3 && v.iter().all(|x| x.is_finite())).then(|| [v[0], v[1], v[2]])
}

fn usage(msg: String) -> Failure {
    Failure {
        code: 2,
        error: anyhow::anyhow!(msg),
    }
}

impl PipelineArgs {
    /// Validates the flags into options.
    // Each flag sets one field of the defaults, in flag order: clearer than
    // one struct literal with a computation per field.
    #[allow(clippy::field_reassign_with_default)]
    pub fn options(&self) -> Result<RigOptions, Failure> {
        let mut o = RigOptions::default();
        o.features = match self.features.trim() {
            "auto" => Features::Auto,
            list if list.contains(':') => Features::Points(
                list.split(',')
                    .map(|p| {
                        point(p)
                            .ok_or_else(|| usage(format!("--features: {p:?} is not a point x:y:z")))
                    })
                    .collect::<Result<_, _>>()?,
            ),
            list => Features::Vertices(
                list.split(',')
                    .map(|p| {
                        p.trim()
                            .parse()
                            .map_err(|_| usage(format!("--features: {p:?} is not a vertex id")))
                    })
                    .collect::<Result<_, _>>()?,
            ),
        };
        for (flag, value) in [("--source", &self.source), ("--head", &self.head)] {
            let Some(s) = value else { continue };
            o.source = if s.contains(':') {
                Source::Point(
                    point(s).ok_or_else(|| usage(format!("{flag}: {s:?} is not a point x:y:z")))?,
                )
            } else {
                Source::Vertex(
                    s.trim().parse().map_err(|_| {
                        usage(format!("{flag}: {s:?} is not a vertex id or a point"))
                    })?,
                )
            };
        }
        if self.head.is_some() {
            o.morphology.head = HeadChoice::Source;
        }
        o.morphology.template = match self.template.as_str() {
            "auto" => Template::Auto,
            "quadruped" => Template::Quadruped,
            "biped" => Template::Biped,
            "none" => Template::None,
            other => {
                return Err(usage(format!(
                    "--template {other:?}: use auto, quadruped, biped or none"
                )));
            }
        };
        o.morphology.names = match self.names.as_str() {
            "semantic" => NameStyle::Semantic,
            "mixamo" => NameStyle::Mixamo,
            other => return Err(usage(format!("--names {other:?}: use semantic or mixamo"))),
        };
        o.harmonic.laplacian = match self.laplacian.as_str() {
            "robust" => LaplacianKind::ROBUST,
            "cotan" => LaplacianKind::Cotan,
            "delaunay" => LaplacianKind::IntrinsicDelaunay,
            other => {
                return Err(usage(format!(
                    "--laplacian: {other:?}: use robust, cotan or delaunay"
                )));
            }
        };
        o.simplify.alpha = match self.alpha.as_str() {
            "auto" => None,
            a => Some(
                a.parse::<f64>()
                    .ok()
                    .filter(|x| (0.0..=1.0).contains(x))
                    .ok_or_else(|| {
                        usage(format!("--alpha: {a:?}: use auto or a number in [0, 1]"))
                    })?,
            ),
        };
        if !(0.0..=1.0).contains(&self.beta) {
            return Err(usage("--beta must be in [0, 1]".into()));
        }
        o.simplify.beta = self.beta;
        if !(self.spatial_beta >= 0.0 && self.spatial_beta.is_finite()) {
            return Err(usage("--spatial-beta must be a number >= 0".into()));
        }
        o.simplify.spatial_beta = self.spatial_beta;
        if !(0.0..0.5).contains(&self.sigma) {
            return Err(usage("--sigma must be in [0, 0.5)".into()));
        }
        o.embed.sigma = self.sigma;
        let sub = self.subdivide.trim();
        o.embed.subdivide =
            if sub == "none" {
                Subdivide::None
            } else if sub == "auto" {
                Subdivide::Auto
            } else if let Some(g) = sub.strip_prefix("gamma=") {
                Subdivide::Gamma(
                    g.parse::<f64>()
                        .ok()
                        .filter(|x| *x > 0.0 && *x <= 1.0)
                        .ok_or_else(|| {
                            usage(format!("--subdivide gamma={g}: use a number in (0, 1]"))
                        })?,
                )
            } else if let Some(n) = sub.strip_prefix("joints=") {
                Subdivide::Joints(n.parse().ok().filter(|&x: &usize| x <= 10_000).ok_or_else(
                    || usage(format!("--subdivide joints={n}: use a count up to 10000")),
                )?)
            } else if let Some(list) = sub.strip_prefix("arcs=") {
                Subdivide::Arcs(
                    list.split(',')
                        .map(|a| {
                            a.trim().parse().map_err(|_| {
                                usage(format!("--subdivide arcs: {a:?} is not an arc id"))
                            })
                        })
                        .collect::<Result<_, _>>()?,
                )
            } else {
                return Err(usage(format!(
                    "--subdivide {sub:?}: use none, auto, gamma=G, joints=N or arcs=I,J"
                )));
            };
        if let Some(r) = &self.root {
            o.embed.root = RootChoice::Near(
                point(r).ok_or_else(|| usage(format!("--root: {r:?} is not a point x:y:z")))?,
            );
        }
        o.proxy = match self.proxy.as_str() {
            "auto" => ProxyPolicy::Auto,
            "always" => ProxyPolicy::Always,
            "never" => ProxyPolicy::Never,
            other => {
                return Err(usage(format!(
                    "--proxy {other:?}: use auto, always or never"
                )));
            }
        };
        o.pieces = match self.pieces.as_str() {
            "attach" => Pieces::Attach,
            "ignore" => Pieces::Ignore,
            other => return Err(usage(format!("--pieces {other:?}: use attach or ignore"))),
        };
        if !(8..=1024).contains(&self.proxy_resolution) {
            return Err(usage("--proxy-resolution must be in 8..=1024".into()));
        }
        o.proxy_options.resolution = self.proxy_resolution;
        o.proxy_options.vertex_budget = self.vertex_budget;
        Ok(o)
    }

    /// Reads the mesh, or builds the demo.
    pub fn load(&self) -> Result<(RawMesh, String), Failure> {
        match &self.mesh {
            Some(p) => Ok((read(p)?, p.display().to_string())),
            None => Ok((
                crate::cmd::demo::demo_raw(),
                "the built-in demo creature".into(),
            )),
        }
    }
}

/// Reads a mesh file, mapping errors to exit code 3.
pub fn read(path: &Path) -> Result<RawMesh, Failure> {
    reebrig::io::read_mesh(path).map_err(Failure::input)
}
