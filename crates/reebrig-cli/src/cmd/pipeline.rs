//! Options shared by the commands that run the pipeline (`skeleton`, `rig`):
//! parsed and checked by clap (a bad value exits 2 naming what is
//! expected), gathered into [`reebrig::rig::RigOptions`].

use crate::Failure;
use reebrig::embed::{RootChoice, Subdivide};
use reebrig::field::laplacian::LaplacianKind;
use reebrig::mesh::RawMesh;
use reebrig::morphology::{HeadChoice, NameStyle, Template};
use reebrig::proxy::{Pieces, ProxyPolicy};
use reebrig::rig::named::{
    self, parse_features, parse_non_negative, parse_point, parse_sigma, parse_source,
    parse_subdivide, parse_unit,
};
use reebrig::rig::{Features, RigOptions, Source};
use std::path::{Path, PathBuf};

/// `--laplacian`: the edge weights of the harmonic field.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LaplacianArg {
    /// Cotangent weights clamped non-negative (no spurious extremum).
    Robust,
    /// Plain cotangent weights.
    Cotan,
    /// Intrinsic Delaunay cotangent weights.
    #[value(alias = "idt")]
    Delaunay,
}

impl From<LaplacianArg> for LaplacianKind {
    fn from(a: LaplacianArg) -> Self {
        match a {
            LaplacianArg::Robust => LaplacianKind::ROBUST,
            LaplacianArg::Cotan => LaplacianKind::Cotan,
            LaplacianArg::Delaunay => LaplacianKind::IntrinsicDelaunay,
        }
    }
}

/// `--proxy`: when the skeleton is built on a volumetric proxy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ProxyArg {
    /// When the mesh is not one clean closed manifold, or is above the budget.
    Auto,
    /// Always.
    Always,
    /// Never.
    Never,
}

/// `--pieces`: small separate pieces on the proxy path.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PiecesArg {
    /// Each follows the body surface nearest its centre, rigidly.
    Attach,
    /// Left out of the proxy, bound to the root.
    Ignore,
}

/// `--template`: the template skeleton.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TemplateArg {
    /// By the class found (biped, quadruped, other).
    Auto,
    /// The quadruped template.
    Quadruped,
    /// The biped template.
    Biped,
    /// No template: the skeleton of the Reeb graph as it is.
    None,
}

/// `--names`: the joint names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum NamesArg {
    /// pelvis, hip.L, ...
    Semantic,
    /// mixamorig:Hips, ... (bipeds).
    Mixamo,
}

/// Pipeline options (field, simplification, embedding).
#[derive(clap::Args, Clone, Debug)]
pub struct PipelineArgs {
    /// The mesh file (OBJ, OFF, PLY, STL, glTF, GLB). Without it: the
    /// built-in demo creature.
    pub mesh: Option<PathBuf>,
    /// Feature points (the limb tips): `auto`, or a comma-separated list of
    /// vertex ids of the file, or of points `x:y:z`.
    #[arg(long, default_value = "auto", value_name = "auto|LIST", value_parser = parse_features)]
    pub features: Features,
    /// The source (head): a vertex id, or a point `x:y:z`. Default: automatic.
    #[arg(long, value_name = "VERTEX|x:y:z", value_parser = parse_source)]
    pub source: Option<Source>,
    /// Laplacian of the harmonic field.
    #[arg(long, value_enum, default_value_t = LaplacianArg::Robust)]
    pub laplacian: LaplacianArg,
    /// Remove branches lighter than this (0..1 of the field range), or `auto`.
    #[arg(long, default_value = "auto", value_name = "A|auto", value_parser = parse_alpha)]
    pub alpha: Alpha,
    /// Merge saddles closer than this (0..1 of the field range): pairs of
    /// legs then hang from one joint and come out as twins.
    #[arg(long, default_value_t = 0.01, value_parser = parse_unit)]
    pub beta: f64,
    /// Also merge two saddles whose arc is shorter in space than this many
    /// radii of the body between them (0: off).
    #[arg(long, default_value_t = 1.0, value_parser = parse_non_negative)]
    pub spatial_beta: f64,
    /// Accessories never make branches: a tip branch shorter than this
    /// fraction of the bounding-box diagonal (a hat's brim, an armour plate,
    /// a bump), or a small one beyond the five longest at its junction, is
    /// left out and follows the bone it hangs from (0 keeps all).
    #[arg(long, default_value_t = 0.003, value_parser = parse_non_negative)]
    pub accessory_length: f64,
    /// Tip joints this far into their limb (fraction of the limb's range,
    /// in [0, 0.5)).
    #[arg(long, default_value_t = 0.05, value_parser = parse_sigma)]
    pub sigma: f64,
    /// Extra joints: `untemplated` (`auto` on the skeletons no template
    /// applies to: spiders, snakes, fish; a biped's or quadruped's template
    /// places its joints), `none`, `auto` (where the limbs bend, and until
    /// every bone is inside), `gamma=G`, `joints=N`, or `arcs=I,J,...`.
    #[arg(long, default_value = "untemplated", value_name = "untemplated|none|auto|gamma=G|joints=N|arcs=LIST", value_parser = parse_subdivide)]
    pub subdivide: Subdivide,
    /// Root joint: the joint nearest this point `x:y:z`. Default: the axis
    /// joint nearest the centre of mass.
    #[arg(long, value_name = "x:y:z", value_parser = parse_point)]
    pub root: Option<[f64; 3]>,
    /// Build the skeleton on a watertight volumetric proxy.
    #[arg(long, value_enum, default_value_t = ProxyArg::Auto)]
    pub proxy: ProxyArg,
    /// Small separate pieces on the proxy path.
    #[arg(long, value_enum, default_value_t = PiecesArg::Attach)]
    pub pieces: PiecesArg,
    /// Proxy grid cells along the longest side (8..=1024).
    #[arg(long, default_value_t = reebrig::proxy::ProxyOptions::default().resolution,
          value_parser = clap::value_parser!(u32).range(8..=1024))]
    pub proxy_resolution: u32,
    /// Vertex budget: a mesh with more vertices than this takes the proxy
    /// path (its skeleton is built on a proxy of at most about this many
    /// vertices, the weights transferred back); 0: no budget.
    #[arg(long, value_name = "VERTICES", default_value_t = reebrig::proxy::ProxyOptions::default().vertex_budget)]
    pub vertex_budget: usize,
    /// The head (the field's source, where the symmetry walk starts): a
    /// vertex id, or a point `x:y:z`. Default: found automatically.
    #[arg(long, conflicts_with = "source", value_name = "VERTEX|x:y:z", value_parser = parse_source)]
    pub head: Option<Source>,
    /// Template skeleton.
    #[arg(long, value_enum, default_value_t = TemplateArg::Auto)]
    pub template: TemplateArg,
    /// Joint names.
    #[arg(long, value_enum, default_value_t = NamesArg::Semantic)]
    pub names: NamesArg,
}

/// `--alpha`: a threshold in [0, 1], or automatic (`None`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Alpha(pub Option<f64>);

/// `auto` or a number in [0, 1] (the library's parser, as [`Alpha`]).
pub fn parse_alpha(s: &str) -> Result<Alpha, String> {
    named::parse_alpha(s).map(Alpha)
}

impl PipelineArgs {
    /// The library's options from the (already checked) flags: each flag
    /// sets one field of the defaults.
    #[allow(clippy::field_reassign_with_default)]
    pub fn options(&self) -> RigOptions {
        let mut o = RigOptions::default();
        o.features = self.features.clone();
        if let Some(s) = self.source.as_ref().or(self.head.as_ref()) {
            o.source = s.clone();
        }
        if self.head.is_some() {
            o.morphology.head = HeadChoice::Source;
        }
        o.morphology.template = match self.template {
            TemplateArg::Auto => Template::Auto,
            TemplateArg::Quadruped => Template::Quadruped,
            TemplateArg::Biped => Template::Biped,
            TemplateArg::None => Template::None,
        };
        o.morphology.names = match self.names {
            NamesArg::Semantic => NameStyle::Semantic,
            NamesArg::Mixamo => NameStyle::Mixamo,
        };
        o.harmonic.laplacian = self.laplacian.into();
        o.simplify.alpha = self.alpha.0;
        o.simplify.beta = self.beta;
        o.simplify.spatial_beta = self.spatial_beta;
        o.accessory_length = self.accessory_length;
        o.embed.sigma = self.sigma;
        o.embed.subdivide = self.subdivide.clone();
        if let Some(r) = self.root {
            o.embed.root = RootChoice::Near(r);
        }
        o.proxy = match self.proxy {
            ProxyArg::Auto => ProxyPolicy::Auto,
            ProxyArg::Always => ProxyPolicy::Always,
            ProxyArg::Never => ProxyPolicy::Never,
        };
        o.pieces = match self.pieces {
            PiecesArg::Attach => Pieces::Attach,
            PiecesArg::Ignore => Pieces::Ignore,
        };
        o.proxy_options.resolution = self.proxy_resolution;
        o.proxy_options.vertex_budget = self.vertex_budget;
        o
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
