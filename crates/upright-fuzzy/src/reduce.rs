//! Type reduction for interval type-2 TSK systems.
//!
//! All functions take the rules' firing intervals split into `lower` and `upper` slices and the
//! rules' consequents `y`, **sorted ascending by `y`** where the method needs an order (the
//! rule bases sort once at construction). They return `None` when no rule fires (Σ upper = 0),
//! leaving the fallback to the caller. None of them allocates or panics.
//!
//! Methods, with the literature they follow:
//! - [`karnik_mendel_left`]/[`karnik_mendel_right`]: the exact centroid ends y_l, y_r
//!   (Karnik & Mendel 2001), found by a walk over the switch points that stops at the first
//!   candidate that does not improve, deciding each step by a product and a comparison (the
//!   switch-point condition) and dividing once. KM's iteration stops at the same switch
//!   point; [`karnik_mendel_iterative_left`] is the classic iteration, kept as a second method
//!   for tests and comparison.
//! - [`enhanced_karnik_mendel_left`]/[`enhanced_karnik_mendel_right`]: EKM (Wu & Mendel 2009) — better
//!   initialisation and incremental sums; exact, like KM.
//! - [`nie_tan`]: y = Σ(f̲+f̄)y / Σ(f̲+f̄) (Nie & Tan 2008), closed form, not exact.
//! - [`begian_melek_mendel`]: y = m·Σf̲y/Σf̲ + n·Σf̄y/Σf̄ (Begian, Melek & Mendel 2008); the
//!   paper's Eq. 14–15 is this with m = n = ½.
//! - [`iasc_left`]/[`iasc_right`]: IASC (Duran, Bernal & Melgarejo 2008), and
//!   [`enhanced_iasc_left`]/[`enhanced_iasc_right`]: enhanced IASC / EIASC (Wu & Nie 2011) —
//!   incremental searches for the same switch points; exact, like KM.
//! - [`wu_mendel_bounds`]: inner and outer bounds on y_l and y_r (Wu & Mendel 2002), with
//!   three crisp outputs: the average of the four bounds ([`UncertaintyBounds::output`], Wu &
//!   Mendel's), the midpoint of the inner or of the outer bounds.
//!
//! The exact methods share one definition and [`ExactMethod`] picks one at run time.
//!
//! **Two uses.** Centre-of-sets type reduction of a TSK rule base: `y` = the rules'
//! consequents, sorted ascending by the caller with `lower`/`upper` = the firing intervals
//! permuted alongside. Centroid type reduction of a sampled interval type-2 set (a Mamdani
//! output): `y` = the sample points (already ascending), `lower`/`upper` = the aggregated
//! lower and upper membership grades there. **Interval consequents** `[y_lo, y_hi]`: every
//! left-end function takes the left ends (sorted by them), every right-end function the right
//! ends (sorted by them); [`karnik_mendel_interval`] and friends take both when one order
//! sorts both.

use crate::interval::Interval;
use upright_num::Real;

/// Left end y_l = min over switch points L of
/// (Σ_{i≤L} f̄ᵢyᵢ + Σ_{i>L} f̲ᵢyᵢ) / (Σ_{i≤L} f̄ᵢ + Σ_{i>L} f̲ᵢ); `y` sorted ascending.
#[inline]
pub fn karnik_mendel_left<T: Real>(lower: &[T], upper: &[T], y: &[T]) -> Option<T> {
    let s = FiringSums::of(lower, upper, y)?;
    Some(left_scan(lower, upper, y, s.num_l, s.den_l))
}

/// Whether the sums and walks skip a rule or level whose upper grade is 0 (it adds exactly
/// nothing, and its switch changes no candidate): on a chip without a floating-point unit
/// (bare metal, not the hard-float ABI), where every addition and product is a library call of
/// some 70 instructions and a comparison with 0 far less, the test pays for itself (the
/// paper's grids fire 3 to 5 of their 9 levels); with an FPU the additions are cheaper than
/// the branches (measured on the Cortex-M4F: 2,881 instructions without the test, 3,292 with).
const SKIP_ZERO_GRADES: bool = cfg!(all(target_os = "none", not(target_abi = "eabihf")));

/// Σf̲y and Σf̲: the "all lower" candidate every walk starts from (the walks reach "all upper"
/// by their own sums, so Σf̄y is never needed).
struct FiringSums<T> {
    num_l: T,
    den_l: T,
}

impl<T: Real> FiringSums<T> {
    /// `None` when no rule fires.
    #[inline(always)]
    fn of(lower: &[T], upper: &[T], y: &[T]) -> Option<Self> {
        let (mut num_l, mut den_l, mut den_u) = (T::ZERO, T::ZERO, T::ZERO);
        for ((&fl, &fu), &yi) in lower.iter().zip(upper).zip(y) {
            if SKIP_ZERO_GRADES && fu == T::ZERO {
                continue;
            }
            den_u += fu;
            num_l += fl * yi;
            den_l += fl;
        }
        (den_u > T::ZERO).then_some(FiringSums { num_l, den_l })
    }
}

/// Right end y_r = max over switch points R of
/// (Σ_{i≤R} f̲ᵢyᵢ + Σ_{i>R} f̄ᵢyᵢ) / (Σ_{i≤R} f̲ᵢ + Σ_{i>R} f̄ᵢ); `y` sorted ascending.
#[inline]
pub fn karnik_mendel_right<T: Real>(lower: &[T], upper: &[T], y: &[T]) -> Option<T> {
    let s = FiringSums::of(lower, upper, y)?;
    Some(right_scan(lower, upper, y, s.num_l, s.den_l))
}

/// Walks the right-end candidates from "all lower", switching rules to their upper grade from
/// the right end, and stops at the first that does not improve. The candidate after switching
/// rule i is a weighted mean of the present one and yᵢ (weight f̄ᵢ − f̲ᵢ ≥ 0), so it is larger
/// exactly when yᵢ exceeds the present candidate — `yᵢ·den > num`, a product and a comparison,
/// no division — and once some yᵢ does not, no later one (smaller, `y` ascending) can (this
/// is Karnik & Mendel's switch-point condition y_R ≤ y_r ≤ y_{R+1}). So the maximum is the
/// first candidate the walk stops at, found with one division in all. A candidate with no
/// weight yet (den = 0, every lower grade 0 so far) is no candidate: the walk goes on. On a
/// chip without a floating-point unit this is what makes the exact reducer affordable (a
/// software division costs several multiplications); on a host it is as fast as the scan of
/// divisions it replaces, which pipelined well but did every one.
#[inline(always)]
fn right_scan<T: Real>(lower: &[T], upper: &[T], y: &[T], mut num: T, mut den: T) -> T {
    for ((&fl, &fu), &yi) in lower.iter().zip(upper).zip(y).rev() {
        // Not firing: switching it changes no candidate, and stopping before it or before the
        // next firing one gives the same (the walk's stop test holds on for larger y).
        if SKIP_ZERO_GRADES && fu == T::ZERO {
            continue;
        }
        if den > T::ZERO && yi * den <= num {
            return num / den;
        }
        let d = fu - fl;
        num += d * yi;
        den += d;
    }
    // Every rule switched: "all upper", whose denominator is positive (Σf̄ > 0, checked by
    // the caller; the walk's sum of Σf̲ and the differences is Σf̄ to its rounding).
    num / den
}

/// Left-end walk from "all lower", switching rules to their upper grade from the left end,
/// stopping at the first candidate that does not decrease (`yᵢ·den ≥ num`; [`right_scan`]).
#[inline(always)]
fn left_scan<T: Real>(lower: &[T], upper: &[T], y: &[T], mut num: T, mut den: T) -> T {
    for ((&fl, &fu), &yi) in lower.iter().zip(upper).zip(y) {
        if SKIP_ZERO_GRADES && fu == T::ZERO {
            continue;
        }
        if den > T::ZERO && yi * den >= num {
            return num / den;
        }
        let d = fu - fl;
        num += d * yi;
        den += d;
    }
    num / den
}

/// Both ends, for consequents sorted ascending `y` shared by both ends (crisp consequents);
/// equal to the two functions above.
#[inline]
pub fn karnik_mendel<T: Real>(lower: &[T], upper: &[T], y: &[T]) -> Option<Interval<T>> {
    let s = FiringSums::of(lower, upper, y)?;
    Some(Interval::new(
        left_scan(lower, upper, y, s.num_l, s.den_l),
        right_scan(lower, upper, y, s.num_l, s.den_l),
    ))
}

fn weighted_mean<T: Real>(w: &[T], y: &[T]) -> Option<T> {
    let (mut num, mut den) = (T::ZERO, T::ZERO);
    for (&wi, &yi) in w.iter().zip(y) {
        num += wi * yi;
        den += wi;
    }
    if den > T::ZERO {
        Some(num / den)
    } else {
        None
    }
}

/// The index `k` with `y[k] <= c < y[k+1]` (clamped to `0..=n-2`), for the iterative methods.
fn switch_index<T: Real>(y: &[T], c: T) -> usize {
    let n = y.len();
    let mut k = 0;
    for (i, &yi) in y.iter().enumerate().take(n.saturating_sub(1)) {
        if yi <= c {
            k = i;
        }
    }
    k
}

fn split_sum<T: Real>(lower: &[T], upper: &[T], y: &[T], k: usize, upper_first: bool) -> (T, T) {
    let (mut num, mut den) = (T::ZERO, T::ZERO);
    for (i, ((&fl, &fu), &yi)) in lower.iter().zip(upper).zip(y).enumerate() {
        let w = if (i <= k) == upper_first { fu } else { fl };
        num += w * yi;
        den += w;
    }
    (num, den)
}

const MAX_ITERATIONS: usize = 64;

fn km_iterative<T: Real>(lower: &[T], upper: &[T], y: &[T], left: bool) -> Option<T> {
    let n = y.len().min(lower.len()).min(upper.len());
    let (y, lower, upper) = (
        y.get(..n).unwrap_or(&[]),
        lower.get(..n).unwrap_or(&[]),
        upper.get(..n).unwrap_or(&[]),
    );
    let mut num = T::ZERO;
    let mut den = T::ZERO;
    for ((&fl, &fu), &yi) in lower.iter().zip(upper).zip(y) {
        let w = T::HALF * (fl + fu);
        num += w * yi;
        den += w;
    }
    if upper.iter().fold(T::ZERO, |a, &b| a + b) <= T::ZERO {
        return None;
    }
    let mut c = num / den;
    for _ in 0..MAX_ITERATIONS {
        let k = switch_index(y, c);
        let (num, den) = split_sum(lower, upper, y, k, left);
        if den <= T::ZERO {
            return karnik_mendel_scan_fallback(lower, upper, y, left);
        }
        let next = num / den;
        if next == c {
            break;
        }
        c = next;
    }
    Some(c)
}

fn karnik_mendel_scan_fallback<T: Real>(
    lower: &[T],
    upper: &[T],
    y: &[T],
    left: bool,
) -> Option<T> {
    if left {
        karnik_mendel_left(lower, upper, y)
    } else {
        karnik_mendel_right(lower, upper, y)
    }
}

/// The classic KM iteration for y_l (start at the mean of the firing interval, switch at the
/// current estimate, repeat until it stops moving). Exact; slower than the scan.
pub fn karnik_mendel_iterative_left<T: Real>(lower: &[T], upper: &[T], y: &[T]) -> Option<T> {
    km_iterative(lower, upper, y, true)
}

/// The classic KM iteration for y_r.
pub fn karnik_mendel_iterative_right<T: Real>(lower: &[T], upper: &[T], y: &[T]) -> Option<T> {
    km_iterative(lower, upper, y, false)
}

fn ekm<T: Real>(lower: &[T], upper: &[T], y: &[T], left: bool) -> Option<T> {
    let n = y.len().min(lower.len()).min(upper.len());
    let total = upper.iter().take(n).fold(T::ZERO, |a, &b| a + b);
    if n == 0 || total <= T::ZERO {
        return None;
    }
    // Wu & Mendel's initial switch points: round(N/2.4) for y_l, round(N/1.7) for y_r
    // (1-based), i.e. the 0-based index below.
    let ratio = if left { 2.4 } else { 1.7 };
    let start = ((n as f64) / ratio + 0.5) as usize;
    let mut k = start.clamp(1, n) - 1;
    let (mut a, mut b) = split_sum(lower, upper, y, k, left);
    if b <= T::ZERO {
        return karnik_mendel_scan_fallback(lower, upper, y, left);
    }
    let mut c = a / b;
    // Below this the incremental denominator has lost its digits to cancellation (it can be
    // a rounding residue of a true 0, e.g. when every lower grade is 0): re-sum it.
    let tiny = T::from_f64(1e-9) * total;
    for _ in 0..MAX_ITERATIONS {
        let k_next = switch_index(y.get(..n).unwrap_or(&[]), c);
        if k_next == k {
            // The incremental sums carry rounding from every move; the answer is re-summed at
            // the switch point found, so EKM returns the same number KM does.
            let (a, b) = split_sum(lower, upper, y, k, left);
            return if b > T::ZERO { Some(a / b) } else { Some(c) };
        }
        // Move the rules between the two switch points from one grade to the other.
        let (from, to) = if k_next > k {
            (k + 1, k_next)
        } else {
            (k_next + 1, k)
        };
        let (mut dn, mut dd) = (T::ZERO, T::ZERO);
        for ((&fl, &fu), &yi) in window(lower, from, to)
            .iter()
            .zip(window(upper, from, to))
            .zip(window(y, from, to))
        {
            dn += (fu - fl) * yi;
            dd += fu - fl;
        }
        let grow = (k_next > k) == left;
        if grow {
            a += dn;
            b += dd;
        } else {
            a -= dn;
            b -= dd;
        }
        if b <= tiny {
            (a, b) = split_sum(lower, upper, y, k_next, left);
        }
        if b <= T::ZERO {
            return karnik_mendel_scan_fallback(lower, upper, y, left);
        }
        c = a / b;
        k = k_next;
    }
    Some(c)
}

/// Enhanced Karnik–Mendel (Wu & Mendel 2009) for y_l.
pub fn enhanced_karnik_mendel_left<T: Real>(lower: &[T], upper: &[T], y: &[T]) -> Option<T> {
    ekm(lower, upper, y, true)
}

/// Enhanced Karnik–Mendel (Wu & Mendel 2009) for y_r.
pub fn enhanced_karnik_mendel_right<T: Real>(lower: &[T], upper: &[T], y: &[T]) -> Option<T> {
    ekm(lower, upper, y, false)
}

/// The three slices cut to their common length, so the searches below can look one rule
/// ahead or behind without reading past the shortest.
#[inline(always)]
fn common<'a, T>(lower: &'a [T], upper: &'a [T], y: &'a [T]) -> (&'a [T], &'a [T], &'a [T]) {
    let n = y.len().min(lower.len()).min(upper.len());
    (
        lower.get(..n).unwrap_or(&[]),
        upper.get(..n).unwrap_or(&[]),
        y.get(..n).unwrap_or(&[]),
    )
}

/// A running sum kept as an unevaluated pair `hi + lo` (cascaded two-sum): adding and later
/// removing the same terms leaves an error of order ε·|sum| + n·ε²·Σ|terms| instead of
/// ε·Σ|terms|, which is what lets IASC's right end subtract from Σf̄ without losing the
/// small denominators near its end.
#[derive(Clone, Copy)]
struct TwoSum<T> {
    hi: T,
    lo: T,
}

impl<T: Real> TwoSum<T> {
    #[inline(always)]
    fn add(&mut self, x: T) {
        let s = self.hi + x;
        let b = s - self.hi;
        let e = (self.hi - (s - b)) + (x - b);
        self.hi = s;
        self.lo += e;
    }

    #[inline(always)]
    fn value(self) -> T {
        self.hi + self.lo
    }
}

/// IASC (Duran, Bernal & Melgarejo 2008) for y_l; `y` sorted ascending.
///
/// Starts from "all lower" (Σf̲y / Σf̲) and switches rules to their upper grade from the
/// left, keeping the smallest candidate, until a candidate is larger than the best so far.
/// Two guards make it exact where the published stopping rule is not: a candidate with a
/// zero denominator (every grade used so far is 0) is skipped instead of stopping the search
/// with NaN, and the search stops only once the rule just switched lies at or above the best
/// value (`y_L ≥ y_l`), the condition under which no later switch can lower it — so a rule
/// with `f̲ = f̄` (no change) or a rounding step on a tiny footprint does not end it early.
#[inline]
pub fn iasc_left<T: Real>(lower: &[T], upper: &[T], y: &[T]) -> Option<T> {
    let (lower, upper, y) = common(lower, upper, y);
    let s = FiringSums::of(lower, upper, y)?;
    let (mut a, mut b) = (s.num_l, s.den_l);
    // IASC's initial bound: the largest consequent is above every candidate.
    let mut best = y.last().copied().unwrap_or(T::ZERO);
    for ((&fl, &fu), &yi) in lower.iter().zip(upper).zip(y) {
        let d = fu - fl;
        a += d * yi;
        b += d;
        if b > T::ZERO {
            let c = a / b;
            if c > best && yi >= best {
                break;
            }
            best = best.min(c);
        }
    }
    Some(best)
}

/// IASC (Duran, Bernal & Melgarejo 2008) for y_r; `y` sorted ascending.
///
/// As published: starts from "all upper" (Σf̄y / Σf̄) and switches rules to their lower
/// grade from the left, keeping the largest candidate, until a candidate is smaller than the
/// best. The sums are taken down from Σf̄ here, so they are kept as compensated pairs (see
/// `TwoSum`), and a candidate is skipped when its denominator is exactly zero — known without
/// rounding: every remaining upper grade and every switched lower grade is 0. The same stop
/// guard as [`iasc_left`] applies: stop only once the rule just switched lies at or above the
/// best value (`y_R ≥ y_r`), after which every later switch lowers the mean or keeps it.
#[inline]
pub fn iasc_right<T: Real>(lower: &[T], upper: &[T], y: &[T]) -> Option<T> {
    let (lower, upper, y) = common(lower, upper, y);
    let mut num = TwoSum {
        hi: T::ZERO,
        lo: T::ZERO,
    };
    let mut den = num;
    // The last rule with a positive upper grade: past it, only switched lower grades weigh.
    let mut last_upper = None;
    for (i, (&fu, &yi)) in upper.iter().zip(y).enumerate() {
        num.add(fu * yi);
        den.add(fu);
        if fu > T::ZERO {
            last_upper = Some(i);
        }
    }
    let last_upper = last_upper?;
    let mut best = y.first().copied().unwrap_or(T::ZERO);
    let mut lower_seen = false;
    for (i, ((&fl, &fu), &yi)) in lower.iter().zip(upper).zip(y).enumerate() {
        num.add(-(fu * yi));
        num.add(fl * yi);
        den.add(-fu);
        den.add(fl);
        lower_seen |= fl > T::ZERO;
        if i < last_upper || lower_seen {
            let c = num.value() / den.value();
            if c < best && yi >= best {
                break;
            }
            best = best.max(c);
        }
    }
    Some(best)
}

/// Enhanced IASC (Wu & Nie 2011) for y_l; `y` sorted ascending.
///
/// From "all lower", switches rules to their upper grade from the left and stops as soon as
/// the current value is at or below the next consequent (`y_l ≤ y_{L+1}`): the exact
/// optimality condition, so no candidate is compared with another. Sums only grow from Σf̲;
/// a candidate with a zero denominator is NaN, fails the test and the search goes on.
#[inline]
pub fn enhanced_iasc_left<T: Real>(lower: &[T], upper: &[T], y: &[T]) -> Option<T> {
    let (lower, upper, y) = common(lower, upper, y);
    let s = FiringSums::of(lower, upper, y)?;
    let (mut a, mut b) = (s.num_l, s.den_l);
    let mut next = y.iter().skip(1);
    for ((&fl, &fu), &yi) in lower.iter().zip(upper).zip(y) {
        let d = fu - fl;
        a += d * yi;
        b += d;
        match next.next() {
            Some(&y_next) => {
                let c = a / b;
                if c <= y_next {
                    return Some(c);
                }
            }
            None => break,
        }
    }
    // Every rule switched: "all upper", whose denominator Σf̄ is positive.
    Some(a / b)
}

/// Enhanced IASC (Wu & Nie 2011) for y_r; `y` sorted ascending.
///
/// From "all lower", switches rules to their upper grade from the right and stops as soon as
/// the current value is at or above the previous consequent (`y_r ≥ y_{R−1}`).
#[inline]
pub fn enhanced_iasc_right<T: Real>(lower: &[T], upper: &[T], y: &[T]) -> Option<T> {
    let (lower, upper, y) = common(lower, upper, y);
    let s = FiringSums::of(lower, upper, y)?;
    let (mut a, mut b) = (s.num_l, s.den_l);
    let mut prev = y.iter().rev().skip(1);
    for ((&fl, &fu), &yi) in lower.iter().zip(upper).zip(y).rev() {
        let d = fu - fl;
        a += d * yi;
        b += d;
        match prev.next() {
            Some(&y_prev) => {
                let c = a / b;
                if c >= y_prev {
                    return Some(c);
                }
            }
            None => break,
        }
    }
    Some(a / b)
}

/// The exact type reducers: every one gives the interval `[y_l, y_r]` of the definitions of
/// [`karnik_mendel_left`] / [`karnik_mendel_right`] (to rounding), by a different search.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExactMethod {
    /// [`karnik_mendel_left`] / [`karnik_mendel_right`]: a scan over every switch point.
    KarnikMendel,
    /// [`karnik_mendel_iterative_left`] / [`karnik_mendel_iterative_right`]: KM's iteration.
    KarnikMendelIterative,
    /// [`enhanced_karnik_mendel_left`] / [`enhanced_karnik_mendel_right`].
    EnhancedKarnikMendel,
    /// [`iasc_left`] / [`iasc_right`].
    Iasc,
    /// [`enhanced_iasc_left`] / [`enhanced_iasc_right`].
    EnhancedIasc,
}

impl ExactMethod {
    /// y_l by this method; `y` sorted ascending (the left ends of interval consequents).
    #[inline]
    pub fn left<T: Real>(self, lower: &[T], upper: &[T], y: &[T]) -> Option<T> {
        match self {
            ExactMethod::KarnikMendel => karnik_mendel_left(lower, upper, y),
            ExactMethod::KarnikMendelIterative => karnik_mendel_iterative_left(lower, upper, y),
            ExactMethod::EnhancedKarnikMendel => enhanced_karnik_mendel_left(lower, upper, y),
            ExactMethod::Iasc => iasc_left(lower, upper, y),
            ExactMethod::EnhancedIasc => enhanced_iasc_left(lower, upper, y),
        }
    }

    /// y_r by this method; `y` sorted ascending (the right ends of interval consequents).
    #[inline]
    pub fn right<T: Real>(self, lower: &[T], upper: &[T], y: &[T]) -> Option<T> {
        match self {
            ExactMethod::KarnikMendel => karnik_mendel_right(lower, upper, y),
            ExactMethod::KarnikMendelIterative => karnik_mendel_iterative_right(lower, upper, y),
            ExactMethod::EnhancedKarnikMendel => enhanced_karnik_mendel_right(lower, upper, y),
            ExactMethod::Iasc => iasc_right(lower, upper, y),
            ExactMethod::EnhancedIasc => enhanced_iasc_right(lower, upper, y),
        }
    }

    /// `[y_l, y_r]` for interval consequents `[y_lo[i], y_hi[i]]`: y_l from the left ends,
    /// y_r from the right ends, both slices ascending in the one rule order of `lower` and
    /// `upper` (true whenever sorting by `lo` also sorts `hi`, e.g. consequents of equal
    /// widths). When the two ends need different orders, call [`Self::left`] with the grades
    /// permuted into `y_lo`'s order and [`Self::right`] with them in `y_hi`'s order. Crisp
    /// consequents pass the same slice twice; for centroid type reduction that is the sample
    /// points with the aggregated lower and upper grades.
    #[inline]
    pub fn interval<T: Real>(
        self,
        lower: &[T],
        upper: &[T],
        y_lo: &[T],
        y_hi: &[T],
    ) -> Option<Interval<T>> {
        Some(Interval::new(
            self.left(lower, upper, y_lo)?,
            self.right(lower, upper, y_hi)?,
        ))
    }
}

/// KM's `[y_l, y_r]` for interval consequents: y_l over `y_lo`, y_r over `y_hi` (both
/// ascending in the slices' order; see [`ExactMethod::interval`]).
#[inline]
pub fn karnik_mendel_interval<T: Real>(
    lower: &[T],
    upper: &[T],
    y_lo: &[T],
    y_hi: &[T],
) -> Option<Interval<T>> {
    ExactMethod::KarnikMendel.interval(lower, upper, y_lo, y_hi)
}

/// EKM's `[y_l, y_r]` for interval consequents (see [`karnik_mendel_interval`]).
#[inline]
pub fn enhanced_karnik_mendel_interval<T: Real>(
    lower: &[T],
    upper: &[T],
    y_lo: &[T],
    y_hi: &[T],
) -> Option<Interval<T>> {
    ExactMethod::EnhancedKarnikMendel.interval(lower, upper, y_lo, y_hi)
}

/// IASC's `[y_l, y_r]` for interval consequents (see [`karnik_mendel_interval`]).
#[inline]
pub fn iasc_interval<T: Real>(
    lower: &[T],
    upper: &[T],
    y_lo: &[T],
    y_hi: &[T],
) -> Option<Interval<T>> {
    ExactMethod::Iasc.interval(lower, upper, y_lo, y_hi)
}

/// EIASC's `[y_l, y_r]` for interval consequents (see [`karnik_mendel_interval`]).
#[inline]
pub fn enhanced_iasc_interval<T: Real>(
    lower: &[T],
    upper: &[T],
    y_lo: &[T],
    y_hi: &[T],
) -> Option<Interval<T>> {
    ExactMethod::EnhancedIasc.interval(lower, upper, y_lo, y_hi)
}

/// Nie–Tan: the weighted mean with weights f̲ + f̄ (closed form; no ordering needed).
#[inline]
pub fn nie_tan<T: Real>(lower: &[T], upper: &[T], y: &[T]) -> Option<T> {
    let (mut num, mut den) = (T::ZERO, T::ZERO);
    for ((&fl, &fu), &yi) in lower.iter().zip(upper).zip(y) {
        let w = fl + fu;
        num += w * yi;
        den += w;
    }
    if den > T::ZERO {
        Some(num / den)
    } else {
        None
    }
}

/// The two weighted means BMM combines: `(Σf̲ y_lo / Σf̲, Σf̄ y_hi / Σf̄)`. When no lower grade
/// is positive the first is undefined; it then takes the upper mean (documented fallback, so a
/// set whose lower MF is zero at `x` still yields a defined output).
#[inline]
pub fn begian_melek_mendel_ends<T: Real>(
    lower: &[T],
    upper: &[T],
    y_lo: &[T],
    y_hi: &[T],
) -> Option<Interval<T>> {
    let upper_mean = weighted_mean(upper, y_hi)?;
    let lower_mean = weighted_mean(lower, y_lo).unwrap_or(upper_mean);
    Some(Interval::new(lower_mean, upper_mean))
}

/// BMM with weights: `m · (lower-grade mean) + n · (upper-grade mean)`, the means of
/// [`begian_melek_mendel_ends`] over crisp consequents `y` (no ordering needed). The paper's
/// Eq. 14–15 is m = n = ½. Begian, Melek & Mendel treat m and n as free design parameters:
/// they need not sum to 1 (m + n ≠ 1 scales the output) and may be negative. Returns `None`
/// when no rule fires **or** when `m` or `n` is not finite (NaN or ±∞ would otherwise reach
/// the output); [`crate::IntervalType2Tsk::new`] rejects such weights with
/// [`crate::FuzzyError::InvalidReducer`]. For interval consequents use
/// [`begian_melek_mendel_ends`] with the left and right ends and combine the two means.
#[inline]
pub fn begian_melek_mendel<T: Real>(lower: &[T], upper: &[T], y: &[T], m: T, n: T) -> Option<T> {
    if !(m.is_finite() && n.is_finite()) {
        return None;
    }
    begian_melek_mendel_ends(lower, upper, y, y).map(|e| m * e.lo + n * e.hi)
}

/// Wu–Mendel uncertainty bounds: `inner` and `outer` intervals with
/// `outer.lo ≤ y_l ≤ inner.lo` and `inner.hi ≤ y_r ≤ outer.hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UncertaintyBounds<T> {
    /// `[ȳ_l, y̲_r]`: the inner bounds.
    pub inner: Interval<T>,
    /// `[y̲_l, ȳ_r]`: the outer bounds.
    pub outer: Interval<T>,
}

impl<T: Real> UncertaintyBounds<T> {
    /// Wu & Mendel's crisp output (their Eq. for y in the 2002 paper, and what
    /// [`crate::TypeReducer::WuMendel`] returns): the average of the four bounds,
    /// `(y̲_l + ȳ_l + y̲_r + ȳ_r) / 4` — the midpoint of [`Self::estimate`].
    #[inline]
    pub fn output(&self) -> T {
        T::HALF * (self.inner.mid() + self.outer.mid())
    }

    /// Wu & Mendel's approximation of the KM interval: `[(y̲_l + ȳ_l)/2, (y̲_r + ȳ_r)/2]`,
    /// each end the midpoint of its two bounds (pyit2fls's `WM_algorithm` returns this pair).
    #[inline]
    pub fn estimate(&self) -> Interval<T> {
        Interval::new(
            T::HALF * (self.outer.lo + self.inner.lo),
            T::HALF * (self.inner.hi + self.outer.hi),
        )
    }

    /// Option: the midpoint of the inner bounds, `(ȳ_l + y̲_r)/2` (only the two closed-form
    /// means; no correction term).
    #[inline]
    pub fn inner_midpoint(&self) -> T {
        self.inner.mid()
    }

    /// Option: the midpoint of the outer bounds, `(y̲_l + ȳ_r)/2`.
    #[inline]
    pub fn outer_midpoint(&self) -> T {
        self.outer.mid()
    }
}

/// Wu & Mendel (2002) uncertainty bounds on the KM interval; `y_lo`, `y_hi` are the left
/// and right consequent ends (the same slice twice for crisp consequents or for centroid
/// type reduction). Needs no sorting. The correction term's span `y⁽¹⁾ … y⁽ᴹ⁾` is taken over
/// the fired rules (`f̄ > 0`), as in the textbook form: a rule that does not fire adds nothing
/// to any sum, so the bounds are those of the system without it, and its consequent must not
/// widen them.
pub fn wu_mendel_bounds<T: Real>(
    lower: &[T],
    upper: &[T],
    y_lo: &[T],
    y_hi: &[T],
) -> Option<UncertaintyBounds<T>> {
    let sum_u = upper.iter().fold(T::ZERO, |a, &b| a + b);
    let sum_l = lower.iter().fold(T::ZERO, |a, &b| a + b);
    if sum_u <= T::ZERO {
        return None;
    }
    let yl_u = weighted_mean(upper, y_lo)?;
    let yr_u = weighted_mean(upper, y_hi)?;
    if sum_l <= T::ZERO {
        // Only the upper grades fire: the exact interval is then the span of the consequents
        // of the rules that fire (all weight can sit on the smallest or the largest), so the
        // outer bounds are that span.
        let (min, _) = fired_span(upper, y_lo);
        let (_, max) = fired_span(upper, y_hi);
        return Some(UncertaintyBounds {
            inner: Interval::new(yl_u.min(yr_u), yl_u.max(yr_u)),
            outer: Interval::new(min, max),
        });
    }
    let yl_l = weighted_mean(lower, y_lo)?;
    let yr_l = weighted_mean(lower, y_hi)?;
    let inner_l = yl_l.min(yl_u);
    let inner_r = yr_l.max(yr_u);
    let (y1_lo, ym_lo) = fired_span(upper, y_lo);
    let (y1_hi, ym_hi) = fired_span(upper, y_hi);
    let spread = upper
        .iter()
        .zip(lower)
        .fold(T::ZERO, |a, (&u, &l)| a + (u - l))
        / (sum_u * sum_l);
    // Outer left bound.
    let (mut p, mut q) = (T::ZERO, T::ZERO);
    for ((&fl, &fu), &yi) in lower.iter().zip(upper).zip(y_lo) {
        p += fl * (yi - y1_lo);
        q += fu * (ym_lo - yi);
    }
    let corr_l = if p + q > T::ZERO {
        spread * p * q / (p + q)
    } else {
        T::ZERO
    };
    let (mut p, mut q) = (T::ZERO, T::ZERO);
    for ((&fl, &fu), &yi) in lower.iter().zip(upper).zip(y_hi) {
        p += fu * (yi - y1_hi);
        q += fl * (ym_hi - yi);
    }
    let corr_r = if p + q > T::ZERO {
        spread * p * q / (p + q)
    } else {
        T::ZERO
    };
    Some(UncertaintyBounds {
        inner: Interval::new(inner_l, inner_r),
        outer: Interval::new(inner_l - corr_l, inner_r + corr_r),
    })
}

fn window<T>(s: &[T], from: usize, to: usize) -> &[T] {
    s.get(from..=to).unwrap_or(&[])
}

/// Smallest and largest of `y` over the rules with a positive upper grade (`sum_u > 0`
/// guarantees one).
fn fired_span<T: Real>(upper: &[T], y: &[T]) -> (T, T) {
    let mut min = T::MAX;
    let mut max = -T::MAX;
    for (&fu, &v) in upper.iter().zip(y) {
        if fu > T::ZERO {
            min = min.min(v);
            max = max.max(v);
        }
    }
    (min, max)
}
