//! A new part kind slots in by implementing the traits, touching nothing else: a toy kind
//! whose fingers sit at fixed contacts, each applying one frictionless wrench, with every
//! question answered by brute force over subsets. Code written once against the traits
//! (here `summary`) runs on it and on `Polygon` alike, and the default methods (the
//! rendered stream) behave as the traits promise.

use std::collections::BTreeMap;
use std::io;

use immobilize::closure::positive_span::{separating_pair, SpanPredicates};
use immobilize::enumerate::{Enumerate, Kind, Query, QueryError};
use immobilize::kernel::{orient3, Sign};
use immobilize::part::{FingerError, Part, Polygon};
use immobilize::query::{Counts, FeatureCounts, Progress};

/// A part touched at fixed contacts: contact `i` applies the wrench `wrenches[i]` (small
/// integers, so that every product below is exact in doubles).
struct Contacts {
    wrenches: Vec<[f64; 3]>,
}

/// What the toy kind reports per combination.
#[derive(Clone, Debug, PartialEq)]
struct Combination {
    contacts: Vec<usize>,
}

struct Selection<'a>(&'a Contacts, &'a [usize]);

impl SpanPredicates for Selection<'_> {
    fn len(&self) -> usize {
        self.1.len()
    }
    fn orient(&self, i: usize, j: usize, k: usize) -> Sign {
        let w = |x: usize| self.0.wrenches[self.1[x]];
        orient3(w(i), w(j), w(k))
    }
    fn parallel(&self, i: usize, j: usize) -> bool {
        let (a, b) = (self.0.wrenches[self.1[i]], self.0.wrenches[self.1[j]]);
        a[1] * b[2] == a[2] * b[1] && a[2] * b[0] == a[0] * b[2] && a[0] * b[1] == a[1] * b[0]
    }
}

impl Contacts {
    fn spans(&self, sel: &[usize]) -> bool {
        sel.len() >= 4 && separating_pair(&Selection(self, sel)).is_ok()
    }

    /// Every subset of 2 to `max` contacts that positively spans, in order of size then
    /// lexicographically, with whether a proper subset already does.
    fn combinations(&self, max: usize) -> Vec<(Vec<usize>, bool)> {
        let n = self.wrenches.len();
        let mut out: Vec<(Vec<usize>, bool)> = Vec::new();
        for k in 2..=max.min(n) {
            for mask in 0u32..1 << n {
                if mask.count_ones() as usize != k {
                    continue;
                }
                let sel: Vec<usize> = (0..n).filter(|&i| mask >> i & 1 == 1).collect();
                if self.spans(&sel) {
                    let redundant = out.iter().any(|(s, _)| s.iter().all(|x| sel.contains(x)));
                    out.push((sel, redundant));
                }
            }
        }
        out.sort_by(|a, b| (a.0.len(), &a.0).cmp(&(b.0.len(), &b.0)));
        out
    }

    fn listed(&self, q: &Query) -> Result<Vec<Combination>, QueryError> {
        if q.kind != Kind::Form || !q.is_plain() {
            return Err(QueryError::Invalid(format!("contacts answer plain form closure, not {}", q.kind.name())));
        }
        Ok(self
            .combinations(q.max_fingers)
            .into_iter()
            .filter(|(_, redundant)| q.include_redundant || !redundant)
            .map(|(contacts, _)| Combination { contacts })
            .collect())
    }
}

impl Part for Contacts {
    type Feature = usize;
    type Finger = usize;
    const KIND: &'static str = "contacts";

    fn validate_features(&self, features: &[usize]) -> Result<(), FingerError> {
        let n = self.wrenches.len();
        match features.iter().position(|&f| f >= n) {
            Some(k) => Err(FingerError::MissingVertex { finger: k, vertex: features[k], n }),
            None => Ok(()),
        }
    }
}

impl Enumerate for Contacts {
    type Grasp = Combination;

    fn count(&self, q: &Query, progress: Progress<'_>) -> io::Result<Counts> {
        let mut counts = Counts::new();
        for c in self.listed(q)? {
            *counts.entry(format!("{}c", c.contacts.len())).or_default() += 1;
        }
        if !progress(1, 1) {
            return Err(io::Error::new(io::ErrorKind::Interrupted, "interrupted"));
        }
        Ok(counts)
    }

    fn feature_counts(&self, q: &Query, _progress: Progress<'_>) -> io::Result<FeatureCounts> {
        let mut out = FeatureCounts::new();
        for c in self.listed(q)? {
            let row = out.entry(format!("{}c", c.contacts.len())).or_insert_with(|| vec![0; self.wrenches.len()]);
            c.contacts.iter().for_each(|&i| row[i] += 1);
        }
        Ok(out)
    }

    fn grasps(&self, q: &Query, emit: &mut dyn FnMut(&[Combination]) -> io::Result<()>, progress: Progress<'_>) -> io::Result<()> {
        let all = self.listed(q)?;
        for (k, chunk) in all.chunks(3).enumerate() {
            emit(chunk)?;
            if !progress(k as u64 + 1, all.len().div_ceil(3) as u64) {
                return Err(io::Error::new(io::ErrorKind::Interrupted, "interrupted"));
            }
        }
        Ok(())
    }

    fn admits(&self, kind: &Kind, features: &[usize]) -> Result<bool, QueryError> {
        self.validate_features(features).map_err(QueryError::Finger)?;
        if *kind != Kind::Form {
            return Err(QueryError::Invalid("contacts answer form closure only".into()));
        }
        let mut sel = features.to_vec();
        sel.sort_unstable();
        sel.dedup();
        Ok(self.spans(&sel))
    }

    fn witness(&self, kind: &Kind, features: &[usize]) -> Result<Option<Vec<usize>>, QueryError> {
        // A contact is its own placement.
        Ok(self.admits(kind, features)?.then(|| features.to_vec()))
    }
}

/// Written once against the traits: counts, the number of grasps streamed, and whether
/// every grasp's witness exists.
fn summary<P: Enumerate>(part: &P, q: &Query, features: impl Fn(&P::Grasp) -> Vec<P::Feature>) -> (u64, u64, bool) {
    let counted: u64 = part.count(q, &mut |_, _| true).unwrap().values().sum();
    let (mut streamed, mut witnessed) = (0u64, true);
    part.grasps(
        q,
        &mut |batch| {
            streamed += batch.len() as u64;
            for g in batch {
                witnessed &= part.witness(&q.kind, &features(g)).unwrap().is_some();
            }
            Ok(())
        },
        &mut |_, _| true,
    )
    .unwrap();
    (counted, streamed, witnessed)
}

/// The six signed unit forces through the origin with two torques: an octahedron of
/// wrenches and a few more.
fn cube_part() -> Contacts {
    Contacts {
        wrenches: vec![
            [1., 0., 0.],
            [-1., 0., 0.],
            [0., 1., 1.],
            [0., -1., 1.],
            [0., 0., -1.],
            [1., 1., 0.],
            [-1., -1., -1.],
            [0., 1., -1.],
        ],
    }
}

#[test]
fn a_new_kind_answers_through_the_traits() {
    let part = cube_part();
    let q = Query::new(Kind::Form);
    let (counted, streamed, witnessed) = summary(&part, &q, |g: &Combination| g.contacts.clone());
    assert!(counted > 0 && counted == streamed && witnessed, "{counted} {streamed} {witnessed}");
    // Every subset of four that spans is minimal (three never span R^3), and the
    // redundant ones come in with `include_redundant`.
    let all = part.count(&q.clone().include_redundant(true).max_fingers(5), &mut |_, _| true).unwrap();
    assert_eq!(all["4c"], part.count(&q, &mut |_, _| true).unwrap()["4c"]);
    assert!(all.get("5c").copied().unwrap_or(0) > 0, "{all:?}");
    // Per-feature counts are the listing's tallies.
    let per = part.feature_counts(&q, &mut |_, _| true).unwrap();
    let mut tally = vec![0u64; part.wrenches.len()];
    part.grasps(&q, &mut |b| Ok(b.iter().for_each(|g| g.contacts.iter().for_each(|&i| tally[i] += 1))), &mut |_, _| true)
        .unwrap();
    assert_eq!(per["4c"], tally);
}

#[test]
fn the_default_rendered_stream_keeps_the_order() {
    let part = cube_part();
    let q = Query::new(Kind::Form).include_redundant(true).max_fingers(6);
    let mut plain = Vec::new();
    part.grasps(&q, &mut |b| Ok(plain.extend_from_slice(b)), &mut |_, _| true).unwrap();
    let mut rendered = Vec::new();
    part.grasps_rendered(
        &q,
        &|b: &[Combination]| b.iter().map(|g| format!("{:?}", g.contacts)).collect::<Vec<_>>(),
        &mut |texts| Ok(rendered.extend(texts)),
        &mut |_, _| true,
    )
    .unwrap();
    assert!(plain.len() > 10);
    assert_eq!(rendered, plain.iter().map(|g| format!("{:?}", g.contacts)).collect::<Vec<_>>());
}

#[test]
fn questions_a_kind_does_not_answer_are_errors_not_answers() {
    let part = cube_part();
    let mu = immobilize::kernel::ExactParam::from_f64(0.5).unwrap();
    let e = part.count(&Query::new(Kind::Force(mu)), &mut |_, _| true).unwrap_err();
    assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
    assert!(matches!(part.witness(&Kind::Form, &[0, 99]), Err(QueryError::Finger(_))));
    let e = part.grasps(&Query::new(Kind::Form), &mut |_| Ok(()), &mut |_, _| false).unwrap_err();
    assert_eq!(e.kind(), io::ErrorKind::Interrupted);
}

#[test]
fn the_same_generic_code_runs_on_polygons() {
    let l = Polygon::new(vec![[0., 0.], [3., 0.], [3., 1.], [1., 1.], [1., 3.], [0., 3.]]).unwrap();
    for q in [Query::new(Kind::Form), Query::new(Kind::SecondOrder)] {
        let (counted, streamed, witnessed) = summary(&l, &q, |g| g.features.clone());
        assert!(counted > 0 && counted == streamed && witnessed, "{q:?}");
    }
    let by_kind: BTreeMap<&str, u64> = [Kind::Form, Kind::SecondOrder]
        .into_iter()
        .map(|k| (k.name(), l.count(&Query::new(k.clone()), &mut |_, _| true).unwrap().values().sum()))
        .collect();
    assert_eq!(by_kind["form"], 5);
}
