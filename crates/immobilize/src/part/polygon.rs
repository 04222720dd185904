//! Simple polygons: validation, orientation, concave vertices, the working frame.
//!
//! Validation decides everything exactly: repeated vertices by comparing doubles,
//! self-intersections with Shewchuk's orientation predicate. Vertices stay in file order;
//! the orientation is a sign that flips the inward normals, so every index a user sees
//! is the one in their file.
//!
//! **The working frame.** Every routine reads the part scaled by an exact power of two,
//! `2^-scale`, chosen so that the largest coordinate lies in `[1, 2)`
//! ([`Polygon::scale`]). Exact decisions do not change under a positive scaling; the
//! constructions in doubles (margins, regions, meets, patch grids) then see the same
//! numbers for `P` and `P * 2^k`, so they neither overflow at `2^1000` nor underflow at
//! `2^-1000`, and their results are the same up to the factor `2^k`, bit for bit.
//! The `working_*` accessors ([`Polygon::working_vertex`], [`Polygon::working_edge`], ...)
//! read that frame; [`Polygon::vertices`], [`Polygon::vertex`], [`Polygon::bbox`] and
//! [`Polygon::edge_length`] give the part as given, and [`Polygon::to_part_length`] turns
//! a working length into the part's unit (records are converted before they leave the
//! engine: margins, meets, certificates; patch lengths go in the other way).
//! A part with detail so fine that scaling its largest coordinate down to `[1, 2)` would
//! round it is scaled only as far as is exact; should its largest coordinate then stay
//! beyond `2^64` (one coordinate near `1e300` and another near `1e-300`), it is refused
//! ([`PolygonError::Span`]): no one frame keeps its constructions accurate.

use super::{Feature, Finger, FingerError, Part};
use crate::kernel::{dot_diff_sign, ldexp, orient2d, Approx, Dyadic, Ring, Sign};

/// Orientation of the vertex order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Orientation {
    CounterClockwise,
    Clockwise,
}

/// Why a vertex list is not a simple polygon. Indices are file-order vertex and edge
/// indices.
#[derive(Clone, Debug, PartialEq)]
pub enum PolygonError {
    TooFewVertices { n: usize },
    NonFinite { vertex: usize },
    RepeatedVertex { first: usize, second: usize, at: [f64; 2] },
    ZeroLengthEdge { edge: usize },
    SelfIntersection { first: usize, second: usize, at: [f64; 2] },
    /// No power of two brings the largest coordinate near 1 without rounding another:
    /// the part spans more than the doubles hold in one frame (constructions would
    /// overflow or lose their digits).
    Span { large: usize, small: usize },
}

impl std::fmt::Display for PolygonError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PolygonError::TooFewVertices { n } => {
                write!(f, "a polygon needs at least 3 vertices, got {n}")
            }
            PolygonError::NonFinite { vertex } => {
                write!(f, "vertex v{vertex} has a non-finite coordinate")
            }
            PolygonError::RepeatedVertex { first, second, at } => {
                write!(f, "vertices v{first} and v{second} are both at ({}, {})", at[0], at[1])
            }
            PolygonError::ZeroLengthEdge { edge } => {
                write!(f, "edge e{edge} has zero length (its two vertices coincide)")
            }
            PolygonError::SelfIntersection { first, second, at } => write!(
                f,
                "edges e{first} and e{second} intersect near ({}, {}): the polygon is not simple",
                at[0], at[1]
            ),
            PolygonError::Span { large, small } => write!(
                f,
                "the coordinates span more than doubles hold in one frame: v{large} is so large and v{small} \
                 so small that no exact power-of-two scaling brings the part near 1 (margins, regions and \
                 qualities would overflow or round away); scale the part or drop the tiny detail"
            ),
        }
    }
}

impl std::error::Error for PolygonError {}

/// A simple polygon with validated vertices in file order.
#[derive(Clone, Debug)]
pub struct Polygon {
    /// The vertices in the working frame: `given * 2^-scale`, exactly.
    vertices: Vec<[f64; 2]>,
    /// The vertices as given.
    given: Vec<[f64; 2]>,
    scale: i32,
    orientation: Orientation,
    /// `concave[i]`: vertex i is reflex (interior angle > pi).
    concave: Vec<bool>,
    /// `straight[i]`: vertex i has a straight angle (its edges are collinear).
    straight: Vec<bool>,
    /// The bounding box of `vertices` (read once per combination by the regions).
    working_box: [f64; 4],
    /// The area centroid and the torque length of the quality
    /// (`closure::quality`), in the working frame.
    frame: ([f64; 2], f64),
    /// The part's unit is `10^-decimals` of the unit the vertices are in: a part read
    /// from decimals with at most `decimals` digits after the point is given as those
    /// decimals times `10^decimals` (integers, exact as doubles), and reported in the
    /// file's unit ([`Polygon::with_decimals`]). 0 for parts given as doubles.
    decimals: u32,
}

impl Polygon {
    /// Validates and builds a polygon. Errors name the first problem found, checked in
    /// the order: size, finiteness, zero-length edges, repeated vertices, intersections.
    pub fn new(vertices: Vec<[f64; 2]>) -> Result<Polygon, PolygonError> {
        let n = vertices.len();
        if n < 3 {
            return Err(PolygonError::TooFewVertices { n });
        }
        if let Some(i) = vertices.iter().position(|v| !v[0].is_finite() || !v[1].is_finite()) {
            return Err(PolygonError::NonFinite { vertex: i });
        }
        for i in 0..n {
            if vertices[i] == vertices[(i + 1) % n] {
                return Err(PolygonError::ZeroLengthEdge { edge: i });
            }
        }
        check_repeated(&vertices)?;
        check_simple(&vertices)?;
        let orientation = match signed_area_sign(&vertices) {
            Sign::Positive => Orientation::CounterClockwise,
            Sign::Negative => Orientation::Clockwise,
            // A simple polygon with >= 3 distinct vertices and no overlaps has area.
            Sign::Zero => unreachable!("validated simple polygon with zero area"),
        };
        let sigma = if orientation == Orientation::CounterClockwise { Sign::Positive } else { Sign::Negative };
        let mut concave = vec![false; n];
        let mut straight = vec![false; n];
        for i in 0..n {
            let turn = orient2d(vertices[(i + n - 1) % n], vertices[i], vertices[(i + 1) % n]);
            match turn.times(sigma) {
                Sign::Negative => concave[i] = true,
                Sign::Zero => straight[i] = true,
                Sign::Positive => {}
            }
        }
        let scale = working_scale(&vertices)?;
        let working = if scale == 0 { vertices.clone() } else { vertices.iter().map(|v| [ldexp(v[0], -i64::from(scale)), ldexp(v[1], -i64::from(scale))]).collect() };
        let working_box = bounding_box(&working);
        let frame = torque_frame(&working);
        Ok(Polygon { vertices: working, given: vertices, scale, orientation, concave, straight, working_box, frame, decimals: 0 })
    }

    /// A part read from decimals: `scaled` are its vertices times `10^decimals` (exact
    /// doubles, integers say), `given` the file's decimals as the nearest doubles (what
    /// [`Polygon::vertices`] reports). Every decision is that of `scaled`, which is the
    /// decimal part exactly, up to the scale; lengths come out in the file's unit
    /// ([`Polygon::to_part_length`], rounded once). `given` must have `scaled`'s length.
    pub fn with_decimals(scaled: Vec<[f64; 2]>, given: Vec<[f64; 2]>, decimals: u32) -> Result<Polygon, PolygonError> {
        assert_eq!(scaled.len(), given.len(), "one given vertex per scaled vertex");
        let mut p = Polygon::new(scaled)?;
        if given.iter().any(|v| !v[0].is_finite() || !v[1].is_finite()) {
            let i = given.iter().position(|v| !v[0].is_finite() || !v[1].is_finite()).unwrap_or(0);
            return Err(PolygonError::NonFinite { vertex: i });
        }
        p.given = given;
        p.decimals = decimals;
        Ok(p)
    }

    /// The decimal exponent of the part's unit ([`Polygon::with_decimals`]; 0 for parts
    /// given as doubles).
    pub fn decimals(&self) -> u32 {
        self.decimals
    }

    /// The torque component of a working-frame wrench direction (a certificate `c` with
    /// `c . w >= 0`) in the part's unit: times `2^-scale`, and `10^decimals` for a part
    /// read from decimals, exactly (forces scale by `lambda = 10^decimals 2^-scale`,
    /// torques by `lambda^2`).
    pub fn torque_component_in_part_units(&self, z: &crate::kernel::Dyadic) -> crate::kernel::Dyadic {
        let z = z.mul_pow2(-i64::from(self.scale));
        if self.decimals == 0 {
            z
        } else {
            z.mul(&crate::kernel::Dyadic::from_bigint(num_bigint::BigInt::from(10u32).pow(self.decimals)))
        }
    }

    /// The exponent of the working frame: routines read the part times `2^-scale`.
    pub fn scale(&self) -> i32 {
        self.scale
    }
    /// A length (or a coordinate) of the working frame in the part's unit (`x * 2^scale`,
    /// exact unless it overflows; for a part read from decimals then divided by
    /// `10^decimals`, rounded once).
    pub fn to_part_length(&self, x: f64) -> f64 {
        let y = ldexp(x, i64::from(self.scale));
        if self.decimals == 0 {
            y
        } else {
            div_pow10(y, self.decimals)
        }
    }
    /// A length in the part's unit in the working frame (`x * 2^-scale`, times
    /// `10^decimals` for a part read from decimals).
    pub fn to_working_length(&self, x: f64) -> f64 {
        let y = ldexp(x, -i64::from(self.scale));
        if self.decimals == 0 {
            y
        } else {
            mul_pow10(y, self.decimals)
        }
    }

    pub fn len(&self) -> usize {
        self.vertices.len()
    }
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }
    /// The vertices as given (in the part's unit).
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.given
    }
    /// The vertices in the working frame (see the module doc).
    pub fn working_vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }
    /// Vertex `v<i>` as given (indices modulo the length).
    pub fn vertex(&self, i: usize) -> [f64; 2] {
        self.given[i % self.given.len()]
    }
    /// The endpoints of edge `e<i>` as given.
    pub fn edge(&self, i: usize) -> ([f64; 2], [f64; 2]) {
        (self.vertex(i), self.vertex(i + 1))
    }
    /// Vertex `v<i>` in the working frame (what every routine reads).
    pub fn working_vertex(&self, i: usize) -> [f64; 2] {
        self.vertices[i % self.vertices.len()]
    }
    /// The endpoints of edge `e<i>` in the working frame.
    pub fn working_edge(&self, i: usize) -> ([f64; 2], [f64; 2]) {
        (self.working_vertex(i), self.working_vertex(i + 1))
    }
    pub fn orientation(&self) -> Orientation {
        self.orientation
    }
    /// +1 for counter-clockwise, -1 for clockwise: the factor that turns the left normal
    /// of an edge into its inward normal.
    pub fn sigma(&self) -> f64 {
        match self.orientation {
            Orientation::CounterClockwise => 1.0,
            Orientation::Clockwise => -1.0,
        }
    }
    pub fn is_concave(&self, i: usize) -> bool {
        self.concave[i]
    }
    pub fn is_straight(&self, i: usize) -> bool {
        self.straight[i]
    }
    /// Indices of the concave (reflex) vertices, increasing.
    pub fn concave_vertices(&self) -> Vec<usize> {
        (0..self.len()).filter(|&i| self.concave[i]).collect()
    }
    /// Every edge axis-parallel.
    pub fn is_rectilinear(&self) -> bool {
        (0..self.len()).all(|i| {
            let (a, b) = self.working_edge(i);
            a[0] == b[0] || a[1] == b[1]
        })
    }
    /// `[xmin, ymin, xmax, ymax]` as given.
    pub fn bbox(&self) -> [f64; 4] {
        bounding_box(&self.given)
    }
    /// Euclidean edge length as given (a construction, rounded).
    pub fn edge_length(&self, i: usize) -> f64 {
        let (a, b) = self.edge(i);
        (b[0] - a[0]).hypot(b[1] - a[1])
    }
    /// The area centroid and the largest distance from it to a vertex (the torque length
    /// of the quality), in the working frame.
    pub fn torque_frame(&self) -> ([f64; 2], f64) {
        self.frame
    }
    /// `[xmin, ymin, xmax, ymax]` in the working frame.
    pub fn working_bbox(&self) -> [f64; 4] {
        self.working_box
    }
    /// Euclidean edge length in the working frame (a construction, rounded).
    pub fn working_edge_length(&self, i: usize) -> f64 {
        let (a, b) = self.working_edge(i);
        (b[0] - a[0]).hypot(b[1] - a[1])
    }
    /// Length of the bounding-box diagonal in the working frame (a construction, rounded).
    pub fn working_diameter(&self) -> f64 {
        let b = self.working_bbox();
        (b[2] - b[0]).hypot(b[3] - b[1])
    }
}

/// The part's area centroid and its largest distance to a vertex, in the working frame.
fn torque_frame(vertices: &[[f64; 2]]) -> ([f64; 2], f64) {
    let n = vertices.len();
    // About the first vertex, for accuracy.
    let o = vertices[0];
    let (mut a2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let p = [vertices[i][0] - o[0], vertices[i][1] - o[1]];
        let q = [vertices[(i + 1) % n][0] - o[0], vertices[(i + 1) % n][1] - o[1]];
        let w = p[0] * q[1] - q[0] * p[1];
        a2 += w;
        cx += (p[0] + q[0]) * w;
        cy += (p[1] + q[1]) * w;
    }
    let c = if a2 != 0.0 && a2.is_finite() { [o[0] + cx / (3.0 * a2), o[1] + cy / (3.0 * a2)] } else { o };
    let rho = vertices.iter().map(|v| (v[0] - c[0]).hypot(v[1] - c[1])).fold(0.0, f64::max);
    (c, if rho > 0.0 && rho.is_finite() { rho } else { 1.0 })
}

/// The powers of ten that are doubles exactly.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20,
    1e21, 1e22,
];

/// `x / 10^k`: one correctly rounded division while `10^k` is a double (k <= 22).
fn div_pow10(x: f64, k: u32) -> f64 {
    if k <= 22 {
        x / POW10[k as usize]
    } else {
        // Steps of exact powers of ten: a few roundings (a construction).
        let mut y = x;
        let mut k = k;
        while k > 0 {
            let s = k.min(22);
            y /= POW10[s as usize];
            k -= s;
        }
        y
    }
}

/// `x * 10^k` (correctly rounded while `10^k` is a double).
fn mul_pow10(x: f64, k: u32) -> f64 {
    let mut y = x;
    let mut k = k;
    while k > 0 {
        let s = k.min(22);
        y *= POW10[s as usize];
        k -= s;
    }
    y
}

fn bounding_box(vertices: &[[f64; 2]]) -> [f64; 4] {
    let mut b = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
    for v in vertices {
        b[0] = b[0].min(v[0]);
        b[1] = b[1].min(v[1]);
        b[2] = b[2].max(v[0]);
        b[3] = b[3].max(v[1]);
    }
    b
}

/// `floor(log2 |x|)` of a finite non-zero double.
fn exponent(x: f64) -> i32 {
    let bits = x.abs().to_bits();
    let biased = (bits >> 52) as i32;
    if biased > 0 {
        biased - 1023
    } else {
        (63 - bits.leading_zeros() as i32) - 1074
    }
}

/// How far the working frame may leave `[1, 2)` for the largest coordinate: beyond it
/// the constructions (products of up to a few coordinates) would near the ends of the
/// doubles' range.
const SPAN_LIMIT: i32 = 64;

/// The exponent of the lowest set bit of a nonzero double.
fn lowest_bit(x: f64) -> i32 {
    let bits = x.abs().to_bits();
    let (biased, mantissa) = ((bits >> 52) as i32, bits & ((1u64 << 52) - 1));
    if biased == 0 {
        -1074 + mantissa.trailing_zeros() as i32
    } else {
        biased - 1075 + (mantissa | (1u64 << 52)).trailing_zeros() as i32
    }
}

/// The scale that puts the largest coordinate in `[1, 2)`. Scaling up is always exact;
/// scaling down stops where it would round the finest coordinate (its lowest bit below
/// `2^-1074`), and a part that then stays beyond `2^SPAN_LIMIT` is refused: it spans the
/// whole range of doubles, and no one frame keeps its constructions accurate.
fn working_scale(vertices: &[[f64; 2]]) -> Result<i32, PolygonError> {
    let coords = || vertices.iter().flat_map(|v| [v[0], v[1]]);
    let big = coords().map(f64::abs).fold(0.0f64, f64::max);
    if big == 0.0 {
        return Ok(0);
    }
    let s = exponent(big);
    if s <= 0 {
        return Ok(s);
    }
    let finest = coords().filter(|c| *c != 0.0).map(lowest_bit).min().expect("a nonzero coordinate");
    let scale = s.min(finest + 1074);
    if s - scale > SPAN_LIMIT {
        let at = |pred: &dyn Fn(f64) -> bool| vertices.iter().position(|v| pred(v[0]) || pred(v[1])).expect("present");
        let large = at(&|c: f64| c.abs() == big);
        let small = at(&|c: f64| c != 0.0 && lowest_bit(c) == finest);
        return Err(PolygonError::Span { large, small });
    }
    debug_assert!(coords().all(|c| ldexp(ldexp(c, -i64::from(scale)), i64::from(scale)) == c));
    Ok(scale)
}

/// Grasps of more fingers than this are refused (the O(m^3) tests stay instant).
pub const MAX_FINGERS: usize = 8;

/// Checks that fingers can be placed on the part.
pub fn validate_fingers(part: &Polygon, fingers: &[Finger]) -> Result<(), FingerError> {
    if fingers.is_empty() {
        return Err(FingerError::NoFingers);
    }
    if fingers.len() > MAX_FINGERS {
        return Err(FingerError::TooMany { count: fingers.len(), max: MAX_FINGERS });
    }
    let n = part.len();
    for (k, f) in fingers.iter().enumerate() {
        match f {
            Finger::Edge { edge, t } => {
                if *edge >= n {
                    return Err(FingerError::MissingEdge { finger: k, edge: *edge, n });
                }
                let inside = t.cmp_int(0) == std::cmp::Ordering::Greater && t.cmp_int(1) == std::cmp::Ordering::Less;
                if !inside {
                    return Err(FingerError::TOutOfRange { finger: k, edge: *edge, t: format!("{}", t.value()) });
                }
            }
            Finger::Vertex { vertex } => {
                if *vertex >= n {
                    return Err(FingerError::MissingVertex { finger: k, vertex: *vertex, n });
                }
                if !part.is_concave(*vertex) {
                    return Err(FingerError::ConvexVertex {
                        finger: k,
                        vertex: *vertex,
                        straight: part.is_straight(*vertex),
                    });
                }
            }
        }
    }
    Ok(())
}

impl Part for Polygon {
    type Feature = Feature;
    type Finger = Finger;
    const KIND: &'static str = "polygon";

    fn validate_features(&self, features: &[Feature]) -> Result<(), FingerError> {
        let probe: Vec<Finger> = features
            .iter()
            .map(|f| match *f {
                Feature::Edge(e) => Finger::edge(e, 0.5),
                Feature::Vertex(v) => Finger::vertex(v),
            })
            .collect();
        validate_fingers(self, &probe)
    }
}

fn check_repeated(vertices: &[[f64; 2]]) -> Result<(), PolygonError> {
    let mut order: Vec<usize> = (0..vertices.len()).collect();
    order.sort_by(|&i, &j| {
        vertices[i][0].total_cmp(&vertices[j][0]).then(vertices[i][1].total_cmp(&vertices[j][1])).then(i.cmp(&j))
    });
    let mut found: Option<(usize, usize)> = None;
    for w in order.windows(2) {
        let (i, j) = (w[0], w[1]);
        // -0.0 and 0.0 are the same point.
        if vertices[i][0] == vertices[j][0] && vertices[i][1] == vertices[j][1] {
            let pair = (i.min(j), i.max(j));
            if found.map_or(true, |f| pair < f) {
                found = Some(pair);
            }
        }
    }
    match found {
        Some((first, second)) => Err(PolygonError::RepeatedVertex { first, second, at: vertices[first] }),
        None => Ok(()),
    }
}

/// Do closed segments ab and cd share a point? Exact.
fn segments_intersect(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let o1 = orient2d(a, b, c);
    let o2 = orient2d(a, b, d);
    let o3 = orient2d(c, d, a);
    let o4 = orient2d(c, d, b);
    if o1.times(o2) == Sign::Negative && o3.times(o4) == Sign::Negative {
        return true;
    }
    // An endpoint on the other segment (touching, or collinear overlap).
    (o1.is_zero() && within(a, b, c))
        || (o2.is_zero() && within(a, b, d))
        || (o3.is_zero() && within(c, d, a))
        || (o4.is_zero() && within(c, d, b))
}

/// For r collinear with pq: is r inside the closed box of pq (so on the segment)?
fn within(p: [f64; 2], q: [f64; 2], r: [f64; 2]) -> bool {
    r[0] >= p[0].min(q[0]) && r[0] <= p[0].max(q[0]) && r[1] >= p[1].min(q[1]) && r[1] <= p[1].max(q[1])
}

/// A rounded intersection point of two segments, for error messages only.
fn approx_meeting_point(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> [f64; 2] {
    let r = [b[0] - a[0], b[1] - a[1]];
    let s = [d[0] - c[0], d[1] - c[1]];
    let den = r[0] * s[1] - r[1] * s[0];
    if den == 0.0 {
        // Collinear overlap: report an endpoint that lies on the other segment.
        for (p, q, x) in [(a, b, c), (a, b, d), (c, d, a), (c, d, b)] {
            if orient2d(p, q, x).is_zero() && within(p, q, x) {
                return x;
            }
        }
        return c;
    }
    let t = ((c[0] - a[0]) * s[1] - (c[1] - a[1]) * s[0]) / den;
    let p = [a[0] + t * r[0], a[1] + t * r[1]];
    // Extreme magnitudes can overflow this rounded construction: name a vertex instead.
    if p[0].is_finite() && p[1].is_finite() {
        p
    } else {
        a
    }
}

/// Exact simplicity test: non-adjacent edges share no point, adjacent edges share only
/// their common vertex. A Shamos-Hoey sweep decides it in O(n log n): the edges that
/// cross a vertical line keep their order from their start to their end unless two of
/// them meet, and two that meet first are neighbours in that order just before, so only
/// neighbours are ever tested ([`sweep_meets`]). When some pair meets, the error names the
/// first pair in index order, as the pairwise sweep of [`check_simple_pairs`] finds it, on
/// parts small enough for it (on larger ones, the pair the sweep met).
fn check_simple(v: &[[f64; 2]]) -> Result<(), PolygonError> {
    let n = v.len();
    // Adjacent edges overlap beyond their vertex only by turning back along each other.
    let mut first_bad: Option<(usize, usize)> = None;
    for i in 0..n {
        let (p, q, r) = (v[i], v[(i + 1) % n], v[(i + 2) % n]);
        if adjacent_overlap(p, q, r) {
            let pair = if i + 1 == n { (0, n - 1) } else { (i, i + 1) };
            first_bad = Some(first_bad.map_or(pair, |b| b.min(pair)));
        }
    }
    let met = if first_bad.is_some() { first_bad } else { sweep_meets(v) };
    let Some(met) = met else { return Ok(()) };
    if n <= SMALL_SIMPLICITY {
        return check_simple_pairs(v);
    }
    let (first, second) = met;
    let edge = |i: usize| (v[i], v[(i + 1) % n]);
    let ((a, b), (c, d)) = (edge(first), edge(second));
    Err(PolygonError::SelfIntersection { first, second, at: approx_meeting_point(a, b, c, d) })
}

/// Up to this many vertices the error of a non-simple polygon names the first meeting pair
/// in index order (found pairwise, quadratic at worst); beyond, the pair the sweep met.
const SMALL_SIMPLICITY: usize = 20_000;

/// An edge as the sweep sees it: its ends in lexicographic (x, then y) order.
#[derive(Clone, Copy, Debug)]
struct SweepEdge {
    lo: [f64; 2],
    hi: [f64; 2],
    id: usize,
}

fn lex(p: [f64; 2], q: [f64; 2]) -> std::cmp::Ordering {
    p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1]))
}

impl PartialEq for SweepEdge {
    fn eq(&self, o: &Self) -> bool {
        self.id == o.id
    }
}

impl Eq for SweepEdge {}

impl PartialOrd for SweepEdge {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

impl Ord for SweepEdge {
    /// Below or above along the sweep line (a vertical line tilted infinitesimally, so
    /// that vertical edges sweep from their lower end): at the later of the two lower
    /// ends, where both edges are present. Exact; consistent for edges that do not meet,
    /// which is all the sweep needs (it stops at the first meeting).
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        use std::cmp::Ordering;
        if self.id == o.id {
            return Ordering::Equal;
        }
        let (a, b, flip) = if lex(self.lo, o.lo) != Ordering::Greater { (self, o, false) } else { (o, self, true) };
        let mut s = orient2d(a.lo, a.hi, b.lo);
        if s.is_zero() {
            // b starts on a's line (at a's end, say): by where b goes.
            s = orient2d(a.lo, a.hi, b.hi);
        }
        let ord = match s {
            Sign::Positive => Ordering::Less,
            Sign::Negative => Ordering::Greater,
            Sign::Zero => a.id.cmp(&b.id),
        };
        if flip {
            ord.reverse()
        } else {
            ord
        }
    }
}

/// A pair of edges that meet where they must not (non-adjacent edges sharing a point),
/// found by the Shamos-Hoey sweep, or `None` when the polygon is simple. Adjacent edges
/// are known not to overlap (tested before); vertices are distinct.
fn sweep_meets(v: &[[f64; 2]]) -> Option<(usize, usize)> {
    use std::collections::BTreeSet;
    use std::ops::Bound::{Excluded, Unbounded};
    let n = v.len();
    let edges: Vec<SweepEdge> = (0..n)
        .map(|i| {
            let (p, q) = (v[i], v[(i + 1) % n]);
            if lex(p, q) == std::cmp::Ordering::Less {
                SweepEdge { lo: p, hi: q, id: i }
            } else {
                SweepEdge { lo: q, hi: p, id: i }
            }
        })
        .collect();
    // Events: (point, 0 = an edge ends, 1 = an edge starts, edge); at one point the edges
    // that end leave before the ones that start come in.
    let mut events: Vec<([f64; 2], u8, usize)> = Vec::with_capacity(2 * n);
    for e in &edges {
        events.push((e.lo, 1, e.id));
        events.push((e.hi, 0, e.id));
    }
    events.sort_by(|a, b| lex(a.0, b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let adjacent = |i: usize, j: usize| (i + 1) % n == j || (j + 1) % n == i;
    let meet = |a: &SweepEdge, b: &SweepEdge| -> Option<(usize, usize)> {
        let bad = !adjacent(a.id, b.id) && segments_intersect(a.lo, a.hi, b.lo, b.hi);
        bad.then(|| (a.id.min(b.id), a.id.max(b.id)))
    };
    let mut line: BTreeSet<SweepEdge> = BTreeSet::new();
    for &(_, kind, id) in &events {
        let e = edges[id];
        if kind == 1 {
            let below = line.range(..e).next_back().copied();
            let above = line.range((Excluded(e), Unbounded)).next().copied();
            for x in below.iter().chain(above.iter()) {
                if let Some(m) = meet(&e, x) {
                    return Some(m);
                }
            }
            line.insert(e);
        } else {
            let below = line.range(..e).next_back().copied();
            let above = line.range((Excluded(e), Unbounded)).next().copied();
            line.remove(&e);
            if let (Some(a), Some(b)) = (below, above) {
                if let Some(m) = meet(&a, &b) {
                    return Some(m);
                }
            }
        }
    }
    None
}

/// The simplicity test pair by pair, for the error's first pair in index order: edges
/// swept in order of their left end so that only pairs with overlapping x-ranges are
/// tested (quadratic when many edges overlap in x and y).
fn check_simple_pairs(v: &[[f64; 2]]) -> Result<(), PolygonError> {
    let n = v.len();
    let edge = |i: usize| (v[i], v[(i + 1) % n]);
    let mut order: Vec<usize> = (0..n).collect();
    let xmin = |i: usize| v[i][0].min(v[(i + 1) % n][0]);
    let xmax = |i: usize| v[i][0].max(v[(i + 1) % n][0]);
    order.sort_by(|&i, &j| xmin(i).total_cmp(&xmin(j)).then(i.cmp(&j)));
    let mut active: Vec<usize> = Vec::new();
    let mut best: Option<(usize, usize)> = None;
    for &i in &order {
        let x0 = xmin(i);
        active.retain(|&j| xmax(j) >= x0);
        let (a, b) = edge(i);
        let (ylo, yhi) = (a[1].min(b[1]), a[1].max(b[1]));
        for &j in &active {
            let (c, d) = edge(j);
            if c[1].max(d[1]) < ylo || c[1].min(d[1]) > yhi {
                continue;
            }
            let (lo, hi) = (i.min(j), i.max(j));
            let bad = if hi == lo + 1 || (lo == 0 && hi == n - 1) {
                // Adjacent: the shared vertex is where the second edge starts.
                let (p, q, r) = if hi == lo + 1 { (v[lo], v[hi], v[(hi + 1) % n]) } else { (v[n - 1], v[0], v[1]) };
                adjacent_overlap(p, q, r)
            } else {
                segments_intersect(a, b, c, d)
            };
            if bad && best.map_or(true, |f| (lo, hi) < f) {
                best = Some((lo, hi));
            }
        }
        active.push(i);
    }
    match best {
        Some((first, second)) => {
            let (a, b) = edge(first);
            let (c, d) = edge(second);
            Err(PolygonError::SelfIntersection { first, second, at: approx_meeting_point(a, b, c, d) })
        }
        None => Ok(()),
    }
}

/// Edges pq and qr (sharing q) overlap beyond q exactly when they are collinear and qr
/// turns back along pq.
fn adjacent_overlap(p: [f64; 2], q: [f64; 2], r: [f64; 2]) -> bool {
    orient2d(p, q, r).is_zero() && dot_diff_sign(p, q, r) == Sign::Negative
}

/// Exact sign of twice the signed area.
fn signed_area_sign(v: &[[f64; 2]]) -> Sign {
    fn eval<R: Ring>(v: &[[f64; 2]]) -> R {
        let n = v.len();
        // Translate to the first vertex: smaller terms, same area.
        let o = [R::from_f64(v[0][0]), R::from_f64(v[0][1])];
        let mut acc = R::from_f64(0.0);
        for i in 1..n - 1 {
            let ax = R::from_f64(v[i][0]).sub(&o[0]);
            let ay = R::from_f64(v[i][1]).sub(&o[1]);
            let bx = R::from_f64(v[i + 1][0]).sub(&o[0]);
            let by = R::from_f64(v[i + 1][1]).sub(&o[1]);
            acc = acc.add(&ax.mul(&by).sub(&ay.mul(&bx)));
        }
        acc
    }
    eval::<Approx>(v).sign().unwrap_or_else(|| eval::<Dyadic>(v).sign())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sweep against the pairwise test, on polygons of every kind of degeneracy:
    /// random vertex orders on small integer grids (collinear runs, T-junctions, touching
    /// and overlapping edges, vertical edges), random stars (simple) and their perturbed
    /// copies (a vertex moved across other edges).
    #[test]
    fn the_sweep_decides_as_the_pairwise_test() {
        use rand::{seq::SliceRandom, Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(20261222);
        let (mut simple, mut not_simple) = (0, 0);
        for case in 0..6000 {
            let n = rng.gen_range(3..14);
            let v: Vec<[f64; 2]> = if case % 3 == 0 {
                let mut a: Vec<f64> = (0..n).map(|_| rng.gen_range(0.0..std::f64::consts::TAU)).collect();
                a.sort_by(f64::total_cmp);
                let mut pts: Vec<[f64; 2]> =
                    a.iter().map(|&t| { let r = rng.gen_range(1.0..3.0); [r * t.cos(), r * t.sin()] }).collect();
                if case % 2 == 0 {
                    let k = rng.gen_range(0..n);
                    pts[k] = [rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0)];
                }
                pts
            } else {
                let side = if case % 3 == 1 { 3 } else { 5 };
                let mut cells: Vec<[f64; 2]> =
                    (0..side).flat_map(|x| (0..side).map(move |y| [x as f64, y as f64])).collect();
                cells.shuffle(&mut rng);
                cells.truncate(n.min(cells.len()));
                cells
            };
            if v.len() < 3 || (0..v.len()).any(|i| v[i] == v[(i + 1) % v.len()]) || check_repeated(&v).is_err() {
                continue;
            }
            let pairwise = check_simple_pairs(&v).is_ok();
            let m = v.len();
            let turns_back = (0..m).any(|i| adjacent_overlap(v[i], v[(i + 1) % m], v[(i + 2) % m]));
            assert_eq!(turns_back || sweep_meets(&v).is_some(), !pairwise, "case {case}: {v:?}");
            assert_eq!(check_simple(&v).is_ok(), pairwise, "case {case}: {v:?}");
            if pairwise {
                simple += 1;
            } else {
                not_simple += 1;
                // Small parts name the same first pair as before.
                assert_eq!(check_simple(&v), check_simple_pairs(&v), "case {case}");
            }
        }
        assert!(simple > 1000 && not_simple > 1000, "{simple} simple, {not_simple} not");
    }

    /// On parts beyond the pairwise search's size the sweep names a pair that does meet.
    #[test]
    fn a_large_non_simple_part_names_a_meeting_pair() {
        let n = SMALL_SIMPLICITY + 1000;
        let mut v: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / n as f64;
                let r = if i % 2 == 0 { 2.0 } else { 1.0 };
                [r * t.cos(), r * t.sin()]
            })
            .collect();
        assert!(check_simple(&v).is_ok());
        v[n / 2] = [0.0, 0.0]; // into the middle, across the other spikes' base
        v[n / 3] = [-v[n / 3][0], -v[n / 3][1]];
        match check_simple(&v) {
            Err(PolygonError::SelfIntersection { first, second, .. }) => {
                let e = |i: usize| (v[i], v[(i + 1) % n]);
                let ((a, b), (c, d)) = (e(first), e(second));
                assert!(segments_intersect(a, b, c, d), "{first} {second}");
            }
            other => panic!("{other:?}"),
        }
    }

    fn l_shape() -> Vec<[f64; 2]> {
        vec![[0.0, 0.0], [3.0, 0.0], [3.0, 1.0], [1.0, 1.0], [1.0, 3.0], [0.0, 3.0]]
    }

    #[test]
    fn l_shape_has_one_concave_vertex_in_both_orientations() {
        let p = Polygon::new(l_shape()).unwrap();
        assert_eq!(p.orientation(), Orientation::CounterClockwise);
        assert_eq!(p.concave_vertices(), vec![3]);
        let mut r = l_shape();
        r.reverse();
        let q = Polygon::new(r).unwrap();
        assert_eq!(q.orientation(), Orientation::Clockwise);
        assert_eq!(q.concave_vertices(), vec![2]);
        assert!(p.is_rectilinear());
    }

    #[test]
    fn fine_detail_stops_the_working_scale_where_it_would_round() {
        let at = |k: i32| ldexp(1.0, i64::from(k));
        // Largest coordinate 2^100, finest bit 2^-1000: scaled by 2^-74 exactly, the
        // largest coordinate 2^26 in the working frame.
        let p = Polygon::new(vec![[0.0, 0.0], [at(100), 0.0], [at(100), at(100)], [at(-1000), at(100)]]).unwrap();
        assert_eq!(p.scale(), 74);
        assert_eq!(p.working_vertex(1), [at(26), 0.0]);
        assert_eq!(p.working_vertex(3)[0], at(-1074));
        // Without the fine detail: the largest coordinate in [1, 2).
        let q = Polygon::new(vec![[0.0, 0.0], [at(100), 0.0], [at(100), at(100)], [0.0, at(100)]]).unwrap();
        assert_eq!(q.scale(), 100);
        // Beyond 2^64 even after the exact part of the scaling: refused, naming both.
        let e = Polygon::new(vec![[0.0, 0.0], [1e300, 0.0], [1e300, 1e300], [1e-300, 1e300]]).unwrap_err();
        assert!(matches!(e, PolygonError::Span { large: 1, small: 3 }), "{e:?}");
        // A subnormal beside coordinates near 1 keeps the frame as given.
        let r = Polygon::new(vec![[-5e-324, 0.0], [4.0, 0.0], [0.0, 4.0]]).unwrap();
        assert_eq!(r.scale(), 0);
    }

    #[test]
    fn straight_vertex_is_not_concave() {
        let p = Polygon::new(vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]).unwrap();
        assert!(p.is_straight(1));
        assert!(!p.is_concave(1));
    }

    #[test]
    fn errors() {
        assert_eq!(Polygon::new(vec![[0.0, 0.0], [1.0, 0.0]]).unwrap_err(), PolygonError::TooFewVertices { n: 2 });
        assert!(matches!(
            Polygon::new(vec![[0.0, 0.0], [1.0, f64::NAN], [0.0, 1.0]]).unwrap_err(),
            PolygonError::NonFinite { vertex: 1 }
        ));
        assert!(matches!(
            Polygon::new(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).unwrap_err(),
            PolygonError::ZeroLengthEdge { edge: 1 }
        ));
        assert!(matches!(
            Polygon::new(vec![[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [2.0, 2.0], [0.0, 2.0], [1.0, 1.0]]).unwrap_err(),
            PolygonError::RepeatedVertex { first: 2, second: 5, .. }
        ));
        // bow tie
        assert!(matches!(
            Polygon::new(vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]).unwrap_err(),
            PolygonError::SelfIntersection { first: 0, second: 2, .. }
        ));
        // spike folding back along itself
        assert!(matches!(
            Polygon::new(vec![[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]]).unwrap_err(),
            PolygonError::SelfIntersection { .. }
        ));
        // all collinear
        assert!(Polygon::new(vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]).is_err());
        // a vertex touching a non-adjacent edge
        assert!(matches!(
            Polygon::new(vec![[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [2.0, 0.0], [0.0, 4.0]]).unwrap_err(),
            PolygonError::SelfIntersection { .. }
        ));
    }
}
