//! [`Rigger`]: the pipeline as stages that keep their results, so that a
//! caller can change the options of a late stage and run again from it.
//!
//! Results are kept at three levels:
//! - the base (condition, proxy): one per rigger, rebuilt only when the
//!   conditioning, proxy or piece options change;
//! - the front (features, field, Reeb graph): one per source a pass ran
//!   from (the automatic source, the head, a probed tip), and one factored
//!   field problem per set of constrained vertices;
//! - simplify, embed, morphology and skin: computed again on every run
//!   (they take a small part of the time).
//!
//! A run is the sequence of passes of [`super::head`]: the first pass, then
//! at most three more, each a front (usually cached) and the later stages.

use super::base::{Base, build_base};
use super::finish::{morphology_stage, skin_stage};
use super::fold::fold_fans;
use super::front::{Front, Solvers, build_front};
use super::head::{GUESSED_HEAD, PassKind, Rerun, alternative_head, decide, source_at};
use super::shape::{Shape, build_shape, embed_again, with_morphology_input};
use super::stubs::drop_stubs;
use super::{Rig, RigError, RigOptions, Source, Stage};
use crate::embed::{Embedded, Subdivide};
use crate::mesh::RawMesh;
use crate::morphology::{Class, HeadReport, Morphology, Template, Templated};
use std::borrow::Cow;
use std::sync::Arc;
use std::time::Instant;

/// The pipeline with the result of every stage kept.
///
/// ```
/// use reebrig::rig::{Rigger, RigOptions, Stage};
/// let (p, f) = reebrig::shapes::icosphere(1.0, 3).into_parts();
/// let raw = reebrig::mesh::RawMesh { positions: p, faces: f, non_triangle_faces: 0 };
/// let opts = RigOptions::default();
/// let mut rigger = Rigger::new(&raw, &opts, &mut |_| {}).unwrap();
/// let first = rigger.run(&mut |_| {}).unwrap();
/// let fields = rigger.computed(Stage::Field);
/// // A slider moved: simplify again, the fields kept are not solved again.
/// let mut moved = opts.clone();
/// moved.simplify.beta = 0.05;
/// let again = rigger.run_from(Stage::Simplify, &moved, &mut |_| {}).unwrap();
/// assert_eq!(rigger.computed(Stage::Field), fields);
/// assert_eq!(again.weights.len(), first.weights.len());
/// ```
#[derive(Debug)]
pub struct Rigger<'a> {
    raw: Cow<'a, RawMesh>,
    opts: RigOptions,
    base: Base,
    /// Whether the next run's first pass is the one that built the base (it
    /// reports the base's seconds; later passes report 0 for it).
    base_fresh: bool,
    fronts: Vec<(Source, Arc<Front>)>,
    solvers: Solvers,
    computed: [usize; Stage::ALL.len()],
}

/// One pass up to its head.
struct Look {
    kind: PassKind,
    front: Arc<Front>,
    shape: Shape,
    head: HeadReport,
    warnings: Vec<String>,
    timings: Vec<(Stage, f64)>,
    /// Seconds spent finding the head (part of the morphology stage).
    head_seconds: f64,
    start: Instant,
}

/// A pass with its morphology.
struct Finished {
    look: Look,
    morphology: Morphology,
    templated: Option<Templated>,
    seconds: f64,
}

impl Finished {
    /// Whether the pass found a biped or a quadruped.
    fn classifies(&self) -> bool {
        self.morphology.class != Class::Other
    }
}

/// What became of a rerun from a head.
enum Followed {
    /// The rerun (or its retry) is the rig.
    Kept(Box<Finished>),
    /// The pass it started from stays, with a warning saying why.
    Stay(String),
}

/// The pass a run keeps, with its skin weights.
struct Kept {
    finished: Finished,
    embedded: Embedded,
    weights: Vec<Vec<(crate::skeleton::JointId, f64)>>,
    first_pass_timings: Vec<(Stage, f64)>,
}

/// Stage seconds as 0 (a result reused from an earlier pass or run).
fn reused(timings: &[(Stage, f64)]) -> Vec<(Stage, f64)> {
    timings.iter().map(|&(s, _)| (s, 0.0)).collect()
}

impl<'a> Rigger<'a> {
    /// Runs the condition and proxy stages of `raw`.
    ///
    /// # Errors
    /// [`RigError::Condition`], [`RigError::Proxy`].
    pub fn new(
        raw: &'a RawMesh,
        opts: &RigOptions,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<Self, RigError> {
        Self::with_mesh(Cow::Borrowed(raw), opts, progress)
    }

    /// [`Rigger::new`] on a mesh the rigger owns (for callers that keep it
    /// across calls, such as bindings to other languages).
    ///
    /// # Errors
    /// As [`Rigger::new`].
    pub fn from_owned(
        raw: RawMesh,
        opts: &RigOptions,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<Rigger<'static>, RigError> {
        Rigger::with_mesh(Cow::Owned(raw), opts, progress)
    }

    fn with_mesh(
        raw: Cow<'a, RawMesh>,
        opts: &RigOptions,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<Self, RigError> {
        let base = build_base(&raw, opts, progress)?;
        let mut rigger = Rigger {
            raw,
            opts: opts.clone(),
            base,
            base_fresh: true,
            fronts: Vec::new(),
            solvers: Solvers::default(),
            computed: [0; Stage::ALL.len()],
        };
        rigger.count_base();
        Ok(rigger)
    }

    /// The options of the last run (or of [`Rigger::new`]).
    pub fn options(&self) -> &RigOptions {
        &self.opts
    }

    /// How many times this rigger computed `stage` (a result taken from
    /// what it kept is not counted): the field of one source is solved
    /// once however many runs read it.
    pub fn computed(&self, stage: Stage) -> usize {
        self.computed[stage as usize]
    }

    /// Runs every stage whose result is not kept, with the current options,
    /// and returns the rig. `progress` is called at the start of each
    /// stage computed.
    ///
    /// # Errors
    /// The first [`RigError`] of the first pass.
    pub fn run(&mut self, progress: &mut dyn FnMut(Stage)) -> Result<Rig, RigError> {
        let kept = self.passes(progress)?;
        let b = &self.base;
        Ok(kept.into_rig(
            b.conditioned.clone(),
            b.path.clone(),
            b.proxy.clone(),
            |f| (*f).clone(),
        ))
    }

    /// Runs again with `opts` from `stage` on: the results of the stages
    /// before it are kept, unless their options differ from the last run's
    /// ([`RigOptions::first_difference`]), in which case the run starts at
    /// the first stage whose options changed. Condition and proxy are kept
    /// or rebuilt together, as are features, field and Reeb graph; from
    /// simplify on everything is computed again.
    ///
    /// # Errors
    /// As [`Rigger::new`] and [`Rigger::run`].
    pub fn run_from(
        &mut self,
        stage: Stage,
        opts: &RigOptions,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<Rig, RigError> {
        let from = opts
            .first_difference(&self.opts)
            .map_or(stage, |d| d.min(stage));
        if from <= Stage::Proxy {
            self.base = build_base(&self.raw, opts, progress)?;
            self.base_fresh = true;
            self.count_base();
            self.solvers.clear();
            self.fronts.clear();
        } else if from <= Stage::Reeb {
            if opts.harmonic != self.opts.harmonic {
                self.solvers.clear();
            }
            self.fronts.clear();
        }
        self.opts = opts.clone();
        self.run(progress)
    }

    /// [`Rigger::run`], handing over the kept results instead of copying them.
    ///
    /// # Errors
    /// As [`Rigger::run`].
    pub fn into_rig(mut self, progress: &mut dyn FnMut(Stage)) -> Result<Rig, RigError> {
        let kept = self.passes(progress)?;
        // The kept pass then holds the only handle on its front.
        self.fronts.clear();
        let (conditioned, path, proxy) = self.base.into_parts();
        Ok(kept.into_rig(conditioned, path, proxy, |f| {
            Arc::try_unwrap(f).unwrap_or_else(|f| (*f).clone())
        }))
    }

    /// Counts the base's stages as computed.
    fn count_base(&mut self) {
        for &(s, _) in &self.base.timings {
            self.computed[s as usize] += 1;
        }
    }

    /// The passes of one run (see [`super::head`]): the first pass, and the
    /// reruns its head decision asks for; the pass kept, with its weights.
    fn passes(&mut self, progress: &mut dyn FnMut(Stage)) -> Result<Kept, RigError> {
        let start = Instant::now();
        let first = self.look(PassKind::First, self.opts.source.clone(), None, progress)?;
        let first_timings = first.timings.clone();
        let auto =
            self.opts.source == Source::Auto && self.opts.morphology.template != Template::None;
        let rerun_start = Instant::now();
        let (finished, wasted) = match decide(PassKind::First, auto, &first.head, &first.shape) {
            Rerun::WithHeadAsSource(head) => match self.follow_head(&first, head, progress) {
                Followed::Kept(f) => (*f, 0.0),
                Followed::Stay(warning) => {
                    let wasted = rerun_start.elapsed().as_secs_f64();
                    let mut first = first;
                    first.warnings.push(warning);
                    (self.finish(first)?, wasted)
                }
            },
            Rerun::Probe(tip) => match self.probe(&first, tip, progress) {
                Some(f) => (f, 0.0),
                None => {
                    let wasted = rerun_start.elapsed().as_secs_f64();
                    (self.finish(first)?, wasted)
                }
            },
            Rerun::KeepOrRetry => {
                let head = first.head.clone();
                let f = self.finish(first)?;
                if f.classifies() {
                    (f, 0.0)
                } else {
                    (self.retry(&f.look, &head, progress).unwrap_or(f), 0.0)
                }
            }
            Rerun::Keep | Rerun::Drop => (self.finish(first)?, 0.0),
        };
        let mut finished = self.untemplated(finished, progress)?;
        if finished.templated.is_none()
            && let Some(e) = fold_fans(&finished.look.shape.embedded)
        {
            finished.look.shape.embedded = e;
        }
        if finished.templated.is_none() {
            let inside = |p: [f64; 3]| self.base.inside(p);
            if let Some(e) = drop_stubs(&finished.look.shape.embedded, &inside) {
                finished.look.shape.embedded = e;
            }
        }
        self.skin(finished, start, wasted, first_timings, progress)
    }

    /// A pass from `source` up to its head: front (kept or computed),
    /// simplify, embed, and the head, `given` by an earlier pass or found.
    fn look(
        &mut self,
        kind: PassKind,
        source: Source,
        given: Option<HeadReport>,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<Look, RigError> {
        let start = Instant::now();
        let mut timings = if std::mem::take(&mut self.base_fresh) {
            self.base.timings.clone()
        } else {
            reused(&self.base.timings)
        };
        let front = self.front(source, progress, &mut timings)?;
        let shape = build_shape(&self.base, &front, &self.opts, progress)?;
        self.computed[Stage::Simplify as usize] += 1;
        self.computed[Stage::Embed as usize] += 1;
        timings.extend_from_slice(&shape.timings);
        let mut warnings = self.base.warnings.clone();
        warnings.extend_from_slice(&shape.warnings);
        progress(Stage::Morphology);
        let t = Instant::now();
        let head = match given {
            Some(h) => HeadReport {
                node: shape.source_simple,
                ..h
            },
            None => with_morphology_input(&self.base, &front, &shape, &self.opts, |input| {
                if kind == PassKind::Probe {
                    crate::morphology::find_head_or_framed(input, &self.opts.morphology)
                } else {
                    crate::morphology::find_head(input, &self.opts.morphology)
                }
            }),
        };
        Ok(Look {
            kind,
            front,
            shape,
            head,
            warnings,
            timings,
            head_seconds: t.elapsed().as_secs_f64(),
            start,
        })
    }

    /// The front of `source`: kept from an earlier pass, or computed.
    fn front(
        &mut self,
        source: Source,
        progress: &mut dyn FnMut(Stage),
        timings: &mut Vec<(Stage, f64)>,
    ) -> Result<Arc<Front>, RigError> {
        if let Some((_, f)) = self.fronts.iter().find(|(s, _)| *s == source) {
            timings.extend(reused(&f.timings));
            return Ok(Arc::clone(f));
        }
        let mut opts = self.opts.clone();
        opts.source = source.clone();
        let f = build_front(
            &self.raw,
            &self.base,
            &opts,
            &source,
            &mut self.solvers,
            progress,
        )?;
        for &(s, _) in &f.timings {
            self.computed[s as usize] += 1;
        }
        timings.extend_from_slice(&f.timings);
        let f = Arc::new(f);
        self.fronts.push((source, Arc::clone(&f)));
        Ok(f)
    }

    /// The morphology of a pass whose head is decided.
    fn finish(&mut self, mut look: Look) -> Result<Finished, RigError> {
        let t = Instant::now();
        let given = look.kind == PassKind::FromHead;
        let (morphology, templated) = morphology_stage(
            &self.base,
            &look.front,
            &look.shape,
            look.head.clone(),
            given,
            &self.opts,
            &mut look.warnings,
        )?;
        self.computed[Stage::Morphology as usize] += 1;
        let seconds = look.head_seconds + t.elapsed().as_secs_f64();
        Ok(Finished {
            look,
            morphology,
            templated,
            seconds,
        })
    }

    /// With [`Subdivide::Untemplated`], the pass kept embedded again with
    /// [`Subdivide::Auto`] on its simplified graph when no template applies
    /// to it (its morphology run again on the new skeleton; the head, a
    /// node of that graph, is kept). The pass as it was when its class changes with the
    /// new joints: the class is read on the skeleton without them.
    fn untemplated(
        &mut self,
        finished: Finished,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<Finished, RigError> {
        if self.opts.embed.subdivide != Subdivide::Untemplated || finished.templated.is_some() {
            return Ok(finished);
        }
        let mut opts = self.opts.clone();
        opts.embed.subdivide = Subdivide::Auto;
        progress(Stage::Embed);
        let (embedded, seconds) = embed_again(
            &self.base,
            &finished.look.front,
            &finished.look.shape,
            &opts,
        )?;
        self.computed[Stage::Embed as usize] += 1;
        // The pass's own look with the new skeleton swapped in, and what
        // puts it back when the pass as it was is kept.
        let Finished {
            mut look,
            morphology,
            templated,
            seconds: pass_seconds,
        } = finished;
        let old = std::mem::replace(&mut look.shape.embedded, embedded);
        let (warnings, timings) = (look.warnings.len(), look.timings.clone());
        // Every shape times its embedding (`build_shape`).
        if let Some(t) = look.timings.iter_mut().find(|t| t.0 == Stage::Embed) {
            t.1 += seconds;
        }
        let again = self.finish(look)?;
        if again.morphology.class == morphology.class {
            return Ok(again);
        }
        let mut look = again.look;
        look.shape.embedded = old;
        look.warnings.truncate(warnings);
        look.timings = timings;
        Ok(Finished {
            look,
            morphology,
            templated,
            seconds: pass_seconds,
        })
    }

    /// A whole pass (up to its morphology) with `head` of `parent` as source.
    fn pass_from_head(
        &mut self,
        parent: &Look,
        head: HeadReport,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<Finished, RigError> {
        let source = source_at(&self.base, &parent.front, &parent.shape, head.node);
        let look = self.look(PassKind::FromHead, source, Some(head), progress)?;
        self.finish(look)
    }

    /// [`Rerun::WithHeadAsSource`] from `parent`.
    fn follow_head(
        &mut self,
        parent: &Look,
        head: HeadReport,
        progress: &mut dyn FnMut(Stage),
    ) -> Followed {
        let rerun = match self.pass_from_head(parent, head.clone(), progress) {
            Ok(r) => r,
            Err(e) => {
                return Followed::Stay(format!(
                    "the pipeline with the head as source failed ({e}); the first source was kept"
                ));
            }
        };
        if rerun.classifies() {
            return Followed::Kept(Box::new(rerun));
        }
        match self.retry(parent, &head, progress) {
            Some(r) => Followed::Kept(Box::new(r)),
            // The rerun from a head barely thicker than another end is kept
            // only when it classifies: the pass from the automatic source
            // stays, which does not depend on how a near-tie fell.
            None if head.confidence >= GUESSED_HEAD => Followed::Kept(Box::new(rerun)),
            None => Followed::Stay(format!(
                "the head is a guess (confidence {:.2}) and the pipeline from it found no class; the first source was kept",
                head.confidence
            )),
        }
    }

    /// The pass from another head of `parent`, when it classifies: the
    /// thickest tip other than `head` from which the limbs pair by geometry
    /// ([`crate::morphology::framed_head`]), else [`alternative_head`].
    fn retry(
        &mut self,
        parent: &Look,
        head: &HeadReport,
        progress: &mut dyn FnMut(Stage),
    ) -> Option<Finished> {
        let framed = with_morphology_input(
            &self.base,
            &parent.front,
            &parent.shape,
            &self.opts,
            |input| crate::morphology::framed_head(input, &[head.node]),
        );
        let alt = match framed {
            Some((node, position, confidence)) => HeadReport {
                node,
                position,
                confidence,
                ..head.clone()
            },
            None => alternative_head(head, &parent.shape)?,
        };
        self.pass_from_head(parent, alt, progress)
            .ok()
            .filter(Finished::classifies)
    }

    /// [`Rerun::Probe`] from `first`: the probe's own decision, `None` when
    /// it fails or finds no axis either.
    fn probe(
        &mut self,
        first: &Look,
        tip: usize,
        progress: &mut dyn FnMut(Stage),
    ) -> Option<Finished> {
        let source = source_at(&self.base, &first.front, &first.shape, tip);
        let mut probe = self.look(PassKind::Probe, source, None, progress).ok()?;
        let auto = self.opts.morphology.template != Template::None;
        match decide(PassKind::Probe, auto, &probe.head, &probe.shape) {
            Rerun::WithHeadAsSource(head) => match self.follow_head(&probe, head, progress) {
                Followed::Kept(f) => Some(*f),
                Followed::Stay(warning) => {
                    probe.warnings.push(warning);
                    self.finish(probe).ok()
                }
            },
            Rerun::Drop => None,
            _ => self.finish(probe).ok(),
        }
    }

    /// The skin stage of the pass kept, and what the rig reports of the
    /// passes before it.
    fn skin(
        &mut self,
        mut finished: Finished,
        start: Instant,
        wasted: f64,
        first_timings: Vec<(Stage, f64)>,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<Kept, RigError> {
        let rerun = finished.look.kind != PassKind::First;
        finished.morphology.rerun = rerun;
        finished.morphology.first_pass_seconds = if rerun {
            finished.look.start.duration_since(start).as_secs_f64()
        } else {
            wasted
        };
        let seconds = finished.seconds;
        finished.look.timings.push((Stage::Morphology, seconds));
        progress(Stage::Skin);
        let t = Instant::now();
        let embedded = match &finished.templated {
            Some(t) => t.embedded.clone(),
            None => finished.look.shape.embedded.clone(),
        };
        let look = &finished.look;
        let (weights, warning) = skin_stage(
            &self.raw,
            &self.base,
            &look.front,
            &look.shape,
            finished.templated.as_ref(),
            &embedded,
            &self.opts,
        )?;
        finished.look.warnings.extend(warning);
        self.computed[Stage::Skin as usize] += 1;
        finished
            .look
            .timings
            .push((Stage::Skin, t.elapsed().as_secs_f64()));
        Ok(Kept {
            finished,
            embedded,
            weights,
            first_pass_timings: if rerun { first_timings } else { Vec::new() },
        })
    }
}

impl Kept {
    /// The rig, from the kept pass and the base's parts.
    fn into_rig(
        self,
        conditioned: crate::mesh::Conditioned,
        path: crate::proxy::RigPath,
        proxy: Option<crate::proxy::Proxy>,
        own: impl FnOnce(Arc<Front>) -> Front,
    ) -> Rig {
        let Finished {
            look, morphology, ..
        } = self.finished;
        let front = own(look.front);
        Rig {
            conditioned,
            path,
            proxy,
            features: front.features,
            source: front.source,
            main_component: front.main_component,
            field: front.field,
            graph: front.graph,
            contour_graph: front.contour_graph,
            simplified: look.shape.simplified,
            embedded: self.embedded,
            morphology,
            weights: self.weights,
            timings: look.timings,
            first_pass_timings: self.first_pass_timings,
            warnings: look.warnings,
        }
    }
}
