//! Every immobilizing grasp of a simple polygon: the polygon's answers to the questions
//! of [`Enumerate`] and [`Regions`], each delegated to the module of its question.
//!
//! - [`combination`]: the exact decision of one combination and its witness (form
//!   closure, thesis chapter 3, with the rectilinear coordinate model of section 3.3 and
//!   the most robust region of chapter 7), below every enumerator;
//! - [`form`]: every minimal form-closure combination of at most four fingers (chapter 3
//!   and every type beyond it): angular walks, four-edge routines, rectilinear products;
//! - [`force`]: force closure with Coulomb friction, at most three fingers (chapter 5);
//! - [`second_order`]: second-order immobility, two or three fingers (chapter 6);
//! - [`regions`]: ranking by robustness and patch combinations (chapter 7).

pub mod combination;
pub(crate) mod force;
pub(crate) mod form;
pub(crate) mod regions;
pub(crate) mod second_order;

use std::io;

use rayon::prelude::*;

use crate::closure::validate_mu;
use crate::kernel::ExactParam;
use crate::grasp::{combination_type, Grasp, Interval, PatchRegion, Region};
use crate::part::{Feature, Finger, Part, Polygon};
use crate::query::{check_epsilon, Algorithm, Counts, FeatureCounts, Kind, PatchQuery, Progress, Query, QueryError};
use super::{render_batches, Enumerate, Regions};
use force::ForceOptions;
use form::FormOptions;
use second_order::SecondOrderOptions;

/// Records per batch of the ranked and sampled streams (they are built whole first).
const CHUNK: usize = 4096;

/// What a query asks of the polygon's routines.
enum Job {
    Form(FormOptions),
    Force(ForceOptions),
    SecondOrder(SecondOrderOptions),
    /// Form closure ranked by margin, best first.
    Ranked(FormOptions, crate::query::Rank),
    /// A uniform sample of `k` form-closure combinations (seeded), in output order.
    Sampled(FormOptions, u64, u64),
}

impl Job {
    fn of(q: &Query) -> Result<Job, QueryError> {
        q.validate()?;
        let fast_routines = q.algorithm == Algorithm::Fast;
        let form = FormOptions {
            max_fingers: q.max_fingers,
            include_redundant: q.include_redundant,
            witnesses: q.witnesses,
            fast_routines,
            ..Default::default()
        };
        Ok(match (&q.kind, q.rank, q.sample) {
            (_, Some(r), _) => Job::Ranked(FormOptions { include_redundant: false, ..form }, r),
            (_, None, Some(s)) => Job::Sampled(form, s.size, s.seed),
            (Kind::Form, None, None) => Job::Form(form),
            (Kind::Force(mu), None, None) => Job::Force(ForceOptions {
                mu: mu.clone(),
                max_fingers: q.max_fingers,
                include_redundant: q.include_redundant,
                witnesses: q.witnesses,
                fast_routines,
            }),
            (Kind::SecondOrder, None, None) => {
                Job::SecondOrder(SecondOrderOptions { max_fingers: q.max_fingers, witnesses: q.witnesses, fast_routines })
            }
        })
    }
}

fn by_type(rows: &[Grasp]) -> Counts {
    let mut counts = Counts::new();
    for g in rows {
        *counts.entry(combination_type(&g.features)).or_default() += 1;
    }
    counts
}

/// The working frame at the engine's surface ([`Polygon::scale`]): lengths in a query go
/// in, lengths in a record come out, in the part's unit.
impl Polygon {
    fn ranked(&self, o: FormOptions, r: crate::query::Rank, progress: Progress<'_>) -> io::Result<Vec<Grasp>> {
        let r = crate::query::Rank { min_margin: self.to_working_length(r.min_margin), ..r };
        let mut out = regions::rank::ranked(self, o, r, progress)?;
        for g in &mut out {
            if let Some(region) = g.region.take() {
                g.region = Some(Box::new(self.region_in_part_units(*region)));
            }
        }
        Ok(out)
    }

    fn region_in_part_units(&self, r: Region) -> Region {
        Region { margin: self.to_part_length(r.margin), ..r }
    }

    /// The quality of every grasp with a witness ([`crate::closure::quality`]), then the
    /// query's quality filter.
    fn qualify(&self, q: &Query, gs: &mut Vec<Grasp>) {
        let mu = match &q.kind {
            Kind::Force(mu) => mu.value(),
            _ => 0.0,
        };
        let fill = |g: &mut Grasp| {
            if !g.witness.is_empty() {
                g.quality = crate::closure::quality::quality(self, &g.witness, mu);
            }
        };
        if gs.len() >= 256 {
            gs.par_iter_mut().for_each(fill);
        } else {
            gs.iter_mut().for_each(fill);
        }
        if let Some(m) = q.min_quality {
            gs.retain(|g| g.quality >= m);
        }
    }

    /// The grasps of `q` (with their qualities) best quality first, the first `top` when
    /// asked; ties keep the enumeration's order.
    fn by_quality(&self, q: &Query, top: Option<usize>, progress: Progress<'_>) -> io::Result<Vec<Grasp>> {
        let plain = Query { by_quality: None, ..q.clone() };
        let mut all: Vec<Grasp> = Vec::new();
        let best_first = |a: &Grasp, b: &Grasp| b.quality.total_cmp(&a.quality);
        self.grasps(
            &plain,
            &mut |gs| {
                all.extend_from_slice(gs);
                if let Some(k) = top {
                    // Bounded memory for top K: keep the best K of what came so far.
                    if all.len() >= 2 * k.max(RANK_KEEP) {
                        all.sort_by(best_first);
                        all.truncate(k);
                    }
                }
                Ok(())
            },
            progress,
        )?;
        all.sort_by(best_first);
        if let Some(k) = top {
            all.truncate(k);
        }
        Ok(all)
    }

    /// The grasps of `q` as the routines give them (no quality, no quality filter).
    fn grasps_bare(&self, q: &Query, emit: &mut dyn FnMut(&[Grasp]) -> io::Result<()>, progress: Progress<'_>) -> io::Result<()> {
        match Job::of(q)? {
            Job::Ranked(o, r) => self.ranked(o, r, progress)?.chunks(CHUNK).try_for_each(emit),
            Job::Sampled(o, k, seed) => form::sample(self, o, k, seed, progress)?.chunks(CHUNK).try_for_each(emit),
            Job::Form(o) => form::batches(self, o, emit, progress),
            Job::Force(o) => force::batches(self, &o, emit, progress),
            Job::SecondOrder(o) => second_order::batches(self, o, emit, progress),
        }
    }
}

/// The ranking by quality with `top` sorts once this many grasps wait (at least).
const RANK_KEEP: usize = 65_536;

impl Enumerate for Polygon {
    type Grasp = Grasp;

    fn count(&self, q: &Query, progress: Progress<'_>) -> io::Result<Counts> {
        if let Some(Some(top)) = q.by_quality {
            return Ok(by_type(&self.by_quality(q, Some(top), progress)?));
        }
        if q.reads_quality() {
            // Counted from the listed grasps (the quality is of their witnesses); a
            // ranking without `top` keeps them all, in another order: no ranking needed.
            let mut counts = Counts::new();
            self.grasps(
                &Query { by_quality: None, ..q.clone() },
                &mut |gs| {
                    gs.iter().for_each(|g| *counts.entry(combination_type(&g.features)).or_default() += 1);
                    Ok(())
                },
                progress,
            )?;
            return Ok(counts);
        }
        match Job::of(&q.clone().witnesses(false))? {
            Job::Form(o) => form::count(self, o, progress),
            Job::Force(o) => force::count(self, &o, progress),
            Job::SecondOrder(o) => second_order::count(self, o, progress),
            Job::Sampled(o, k, seed) => Ok(by_type(&form::sample(self, o, k, seed, progress)?)),
            Job::Ranked(o, r) => Ok(by_type(&self.ranked(o, r, progress)?)),
        }
    }

    fn feature_counts(&self, q: &Query, progress: Progress<'_>) -> io::Result<FeatureCounts> {
        if q.kind != Kind::Form || !q.is_plain() {
            return Err(QueryError::Invalid(format!("per-feature counts are for plain form closure, not {}", q.kind.name())).into());
        }
        if !(2..=4).contains(&q.max_fingers) {
            return Err(QueryError::Invalid(format!("max_fingers = {}: expected 2 to 4", q.max_fingers)).into());
        }
        let opts =
            FormOptions { max_fingers: q.max_fingers, include_redundant: q.include_redundant, witnesses: false, ..Default::default() };
        form::feature_counts(self, opts, progress)
    }

    fn grasps(&self, q: &Query, emit: &mut dyn FnMut(&[Grasp]) -> io::Result<()>, progress: Progress<'_>) -> io::Result<()> {
        if let Some(top) = q.by_quality {
            return self.by_quality(q, top, progress)?.chunks(CHUNK).try_for_each(emit);
        }
        if !q.witnesses {
            return self.grasps_bare(q, emit, progress);
        }
        self.grasps_bare(
            q,
            &mut |gs| {
                let mut v = gs.to_vec();
                self.qualify(q, &mut v);
                if v.is_empty() {
                    Ok(())
                } else {
                    emit(&v)
                }
            },
            progress,
        )
    }

    /// Form closure streams through the pipeline of [`form`]: the calling thread
    /// enumerates while the workers build each batch's witnesses and their qualities, and
    /// render it.
    fn grasps_rendered<T: Send>(
        &self,
        q: &Query,
        render: &(dyn Fn(&[Grasp]) -> T + Sync),
        emit: &mut dyn FnMut(T) -> io::Result<()>,
        progress: Progress<'_>,
    ) -> io::Result<()> {
        match Job::of(q)? {
            Job::Form(o) if q.by_quality.is_none() && q.witnesses => {
                let finish = |mut b: Vec<Grasp>| {
                    self.qualify(q, &mut b);
                    render(&b)
                };
                form::pipelined(self, o, &finish, emit, progress)
            }
            Job::Form(o) if q.by_quality.is_none() => form::pipelined(self, o, &|b: Vec<Grasp>| render(&b), emit, progress),
            _ => render_batches(self, q, render, emit, progress),
        }
    }

    fn admits(&self, kind: &Kind, features: &[Feature]) -> Result<bool, QueryError> {
        self.validate_features(features).map_err(QueryError::Finger)?;
        Ok(match kind {
            Kind::Form => combination::admits_form_closure(self, features),
            Kind::Force(mu) => {
                validate_mu(mu).map_err(QueryError::Finger)?;
                force::admits_force_closure(self, features, mu)
            }
            Kind::SecondOrder => second_order::admits_second_order(self, features).ok_or_else(|| {
                QueryError::Invalid("second-order immobility is decided for combinations of at most three fingers".into())
            })?,
        })
    }

    fn witness(&self, kind: &Kind, features: &[Feature]) -> Result<Option<Vec<Finger>>, QueryError> {
        self.validate_features(features).map_err(QueryError::Finger)?;
        let missing = || QueryError::Invalid("internal error: no witness for an admitted combination".into());
        match kind {
            Kind::SecondOrder => {
                let Some(admits) = second_order::admits_second_order(self, features) else {
                    return Err(QueryError::Invalid(
                        "second-order witnesses are built for three distinct edges or a concave vertex and an edge".into(),
                    ));
                };
                if !admits {
                    return Ok(None);
                }
                let g = second_order::second_order_witness(self, features).ok_or_else(missing)?;
                Ok(Some(g.witness))
            }
            Kind::Form => {
                if !combination::admits_form_closure(self, features) {
                    return Ok(None);
                }
                // The records' witness: near the centre of the most robust region.
                Ok(Some(combination::NormalTable::new(self).witness(features)))
            }
            Kind::Force(mu) => {
                validate_mu(mu).map_err(QueryError::Finger)?;
                if !force::admits_force_closure(self, features, mu) {
                    return Ok(None);
                }
                force::force_closure_witness(self, features, mu).map(Some).ok_or_else(missing)
            }
        }
    }
}

/// At most this many features in one region question (as many fingers as a check takes).
const MAX_REGION_FEATURES: usize = 8;

impl Regions for Polygon {
    fn region(&self, features: &[Feature], mu: Option<&ExactParam>) -> Result<Option<Region>, QueryError> {
        self.validate_features(features).map_err(QueryError::Finger)?;
        if features.len() > MAX_REGION_FEATURES {
            return Err(QueryError::Invalid(format!("{} features: at most {MAX_REGION_FEATURES}", features.len())));
        }
        let r = match friction(mu)? {
            None => combination::region::best_region(self, features, 0.0),
            Some(m) => match combination::region::best_force_region(self, features, m, 0.0) {
                Some(r) => Some(r),
                // Force closure at isolated placements only (or beyond the doubles): the
                // exact witness as a point region, as for form closure.
                None => force::force_closure_witness(self, features, m)
                    .map(|w| Region { intervals: vec![None; features.len()], margin: 0.0, exact: Some(w) }),
            },
        };
        Ok(r.map(|r| self.region_in_part_units(r)))
    }

    fn region_holds(&self, features: &[Feature], intervals: &[Option<Interval>], mu: Option<&ExactParam>) -> Result<bool, QueryError> {
        self.validate_features(features).map_err(QueryError::Finger)?;
        let mu = friction(mu)?;
        let invalid = |m: String| Err(QueryError::Invalid(m));
        if features.len() != intervals.len() {
            return invalid(format!("{} features but {} intervals", features.len(), intervals.len()));
        }
        if features.len() > MAX_REGION_FEATURES {
            return invalid(format!("{} features: at most {MAX_REGION_FEATURES}", features.len()));
        }
        for (k, (f, iv)) in features.iter().zip(intervals).enumerate() {
            match (f, iv) {
                (Feature::Edge(e), Some((a, b))) => {
                    if !(a.is_finite() && b.is_finite() && 0.0 <= *a && a <= b && *b <= 1.0) {
                        return invalid(format!(
                            "interval {k} (edge e{e}): expected 0 <= t_min <= t_max <= 1, got ({a}, {b})"
                        ));
                    }
                }
                (Feature::Edge(e), None) => return invalid(format!("interval {k}: edge e{e} needs (t_min, t_max)")),
                (Feature::Vertex(v), Some(_)) => return invalid(format!("interval {k}: vertex v{v} takes None")),
                (Feature::Vertex(_), None) => {}
            }
        }
        Ok(match mu {
            None => crate::closure::region::region_holds(self, features, intervals),
            Some(m) => crate::closure::region::force_region_holds(self, features, intervals, m),
        })
    }

    fn patch_grid(&self, feature: Feature, epsilon: f64) -> Result<Vec<f64>, QueryError> {
        check_epsilon(epsilon)?;
        match feature {
            Feature::Edge(e) if e < self.len() => {
                regions::patches::check_patches(self, &[e], epsilon, PatchQuery::MAX_PATCHES)?;
                Ok(regions::patches::patch_grid(self, e, epsilon))
            }
            Feature::Edge(e) => Err(QueryError::Invalid(format!("edge e{e}: the part has {} edges", self.len()))),
            Feature::Vertex(v) => Err(QueryError::Invalid(format!("v{v}: patches are cut on edges"))),
        }
    }

    fn validate_patches(&self, q: &PatchQuery) -> Result<(), QueryError> {
        q.validate()?;
        regions::patches::check_patches(self, &(0..self.len()).collect::<Vec<_>>(), q.epsilon, q.max_patches)
    }

    fn patches(
        &self,
        q: &PatchQuery,
        emit: &mut dyn FnMut(&[PatchRegion]) -> io::Result<()>,
        progress: Progress<'_>,
    ) -> io::Result<u64> {
        self.validate_patches(q)?;
        regions::patches::patch_regions(self, *q, false, emit, |_, _| {}, progress)
    }

    fn patch_counts(&self, q: &PatchQuery, progress: Progress<'_>) -> io::Result<Counts> {
        self.validate_patches(q)?;
        let mut counts = Counts::new();
        regions::patches::patch_regions(
            self,
            *q,
            true,
            |_| Ok(()),
            |k, n| *counts.entry(k.to_string()).or_default() += n,
            progress,
        )?;
        Ok(counts)
    }
}

/// The friction of a region question: `None` for form closure (no `mu`, or `mu = 0`:
/// frictionless fingers), else the validated `mu`.
fn friction(mu: Option<&ExactParam>) -> Result<Option<&ExactParam>, QueryError> {
    match mu {
        None => Ok(None),
        Some(m) => {
            validate_mu(m).map_err(QueryError::Finger)?;
            Ok((!m.sign().is_zero()).then_some(m))
        }
    }
}
