//! Checks of pointer arguments: arrays turned into slices after NULL, alignment, size and
//! overlap checks.

use std::mem::size_of;

/// Why an array argument was refused: small and `Copy`, so that the checks on every call build
/// no message; [`describe`](ArgError::describe) words it, out of line, when one is refused
/// (`?` converts it into the call's `String` error).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum ArgError {
    Null {
        name: &'static str,
        n: usize,
    },
    Misaligned {
        name: &'static str,
    },
    TooLong {
        name: &'static str,
        n: usize,
    },
    Overlap {
        out: &'static str,
        input: &'static str,
    },
}

impl ArgError {
    #[cold]
    #[inline(never)]
    pub(super) fn describe(self) -> String {
        match self {
            ArgError::Null { name, n } => format!("{name} is NULL but its length is {n}"),
            ArgError::Misaligned { name } => format!("{name} is not aligned"),
            ArgError::TooLong { name, n } => format!("{name}: length {n} is impossibly large"),
            ArgError::Overlap { out, input } => format!("{out} overlaps {input}"),
        }
    }
}

impl From<ArgError> for String {
    #[cold]
    #[inline(never)]
    fn from(e: ArgError) -> String {
        e.describe()
    }
}

/// `addr != 0 && addr % align == 0` (`align` a power of two) in one comparison: rotated right
/// by log₂ `align`, an aligned address is its multiple count `m` and a misaligned one has a
/// low bit at the top, so the valid addresses are exactly the rotations in
/// `1..=usize::MAX >> log₂ align`.
#[inline(always)]
pub(super) fn non_null_and_aligned(addr: usize, align: usize) -> bool {
    let bits = align.trailing_zeros();
    addr.rotate_right(bits).wrapping_sub(1) < usize::MAX >> bits
}

/// The checks [`input`] and [`output`] share.
#[inline(always)]
fn check<T>(p: *const T, n: usize, name: &'static str) -> Result<(), ArgError> {
    // Two tests, not `non_null_and_aligned`'s one: here that cost 6 instructions per
    // fmi2DoStep + fmi2GetReal more (232 -> 238, `cascade-fmu bench --only layer`).
    if p.is_null() {
        return Err(ArgError::Null { name, n });
    }
    if !p.is_aligned() {
        return Err(ArgError::Misaligned { name });
    }
    if !fits::<T>(n) {
        return Err(ArgError::TooLong { name, n });
    }
    Ok(())
}

#[inline]
pub(super) fn fits<T>(n: usize) -> bool {
    // A constant bound per type: one comparison.
    n <= isize::MAX as usize / size_of::<T>().max(1)
}

/// A checked view of an input array of `n` elements.
///
/// # Safety
/// If `p` is non-null and `n > 0`, it must point to `n` readable, initialised `T`s that are not
/// written during the call.
#[inline]
pub(super) unsafe fn input<'a, T>(
    p: *const T,
    n: usize,
    name: &'static str,
) -> Result<&'a [T], ArgError> {
    if n == 0 {
        return Ok(&[]);
    }
    check(p, n, name)?;
    // SAFETY: non-null, aligned, size within isize::MAX, and valid for `n` elements by the
    // caller's contract.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A checked view of an output array of `n` elements.
///
/// # Safety
/// If `p` is non-null and `n > 0`, it must point to `n` writable `T`s not otherwise accessed
/// during the call (overlap with the call's input arrays is checked by [`disjoint`]).
#[inline]
pub(super) unsafe fn output<'a, T>(
    p: *mut T,
    n: usize,
    name: &'static str,
) -> Result<&'a mut [T], ArgError> {
    if n == 0 {
        return Ok(&mut []);
    }
    check(p, n, name)?;
    // SAFETY: non-null, aligned, size within isize::MAX, and valid for writes of `n` elements by
    // the caller's contract. `T` is a plain C type for which any bit pattern the importer left in
    // the buffer is valid, so exposing it as `&mut [T]` is sound.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// The fast paths' test of a call's two arrays (`fmi2GetReal`'s and `fmi2SetReal`'s `vr[]`
/// and `value[]`): at least one element, both non-NULL and aligned, the length one
/// [`input`]/[`output`] accept, and (if `disjoint_too`) not overlapping. True only where the
/// checked path accepts the arrays; the converse need not hold (`n == 0` takes the checked
/// path).
///
/// The overlap test is one subtraction and one comparison: with `d = b − a` (wrapping), `b`
/// lies at or after `a`'s end when `d ≥ n·|A|`, and `a` at or after `b`'s end when
/// `−d ≥ n·|B|`; both at once are `d − n·|A| ≤ −n·(|A| + |B|)` (wrapping), exact for arrays
/// that exist, which cannot wrap around the address space ([`disjoint`] saturates instead;
/// the unit tests compare the two).
#[inline(always)]
pub(super) fn plain_arrays<A, B>(a: *const A, b: *const B, n: usize, disjoint_too: bool) -> bool {
    let (sa, sb) = (size_of::<A>(), size_of::<B>());
    // `fits` for both: n·(|A| + |B|) ≤ isize::MAX, so the products below do not wrap.
    let ok = n.wrapping_sub(1) < isize::MAX as usize / (sa + sb).max(1)
        && non_null_and_aligned(a as usize, std::mem::align_of::<A>())
        && non_null_and_aligned(b as usize, std::mem::align_of::<B>());
    if !ok || !disjoint_too {
        return ok;
    }
    let d = (b as usize).wrapping_sub(a as usize);
    d.wrapping_sub(n * sa) <= (n * (sa + sb)).wrapping_neg()
}

/// The two arrays and the length of the last `fmi2GetReal` (or `fmi2SetReal`) whose arrays
/// [`plain_arrays`] accepted on an instance's fast path: a master calls with the same buffers
/// at every step, and then the test is three comparisons instead of about twenty
/// instructions. Sound because what [`plain_arrays`] says is a function of the two addresses
/// and the length alone, never of the memory behind them. Until an accepted call, it holds
/// the dangling (non-NULL, aligned) addresses with length 0, which are themselves plain: the
/// empty slices there are valid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PlainSeen {
    a: usize,
    b: usize,
    n: usize,
}

impl PlainSeen {
    /// Nothing seen yet, for arrays of `A` and `B`.
    pub(crate) fn none<A, B>() -> PlainSeen {
        PlainSeen {
            a: std::ptr::NonNull::<A>::dangling().as_ptr() as usize,
            b: std::ptr::NonNull::<B>::dangling().as_ptr() as usize,
            n: 0,
        }
    }

    /// [`plain_arrays`]`(a, b, n, disjoint_too)`, answered from the last accepted call when
    /// the addresses and the length are its own; an accepted call is remembered. The caller
    /// must use one `PlainSeen` for one pair of types and one `disjoint_too`.
    #[inline(always)]
    pub(super) fn admits<A, B>(
        &mut self,
        a: *const A,
        b: *const B,
        n: usize,
        disjoint_too: bool,
    ) -> bool {
        let now = PlainSeen {
            a: a as usize,
            b: b as usize,
            n,
        };
        if now == *self {
            return true;
        }
        let ok = plain_arrays(a, b, n, disjoint_too);
        if ok {
            *self = now;
        }
        ok
    }
}

/// [`plain_arrays`] for FMI 3.0's arrays of different lengths (`valueReferences[]` of `na`
/// and `values[]` of `nb` elements): at least one element each, both non-NULL and aligned, the
/// lengths [`input`]/[`output`] accept, and (if `disjoint_too`) not overlapping; the overlap
/// test as there, with `d − na·|A| ≤ −(na·|A| + nb·|B|)`. (Two length tests instead of
/// [`plain_arrays`]' one: that one stays as it is for FMI 2.0's hot path.)
#[inline(always)]
pub(super) fn plain_arrays2<A, B>(
    a: *const A,
    na: usize,
    b: *const B,
    nb: usize,
    disjoint_too: bool,
) -> bool {
    let (sa, sb) = (size_of::<A>(), size_of::<B>());
    // Each array's bytes ≤ isize::MAX, so their sum does not wrap.
    let ok = na.wrapping_sub(1) < isize::MAX as usize / sa.max(1)
        && nb.wrapping_sub(1) < isize::MAX as usize / sb.max(1)
        && non_null_and_aligned(a as usize, std::mem::align_of::<A>())
        && non_null_and_aligned(b as usize, std::mem::align_of::<B>());
    if !ok || !disjoint_too {
        return ok;
    }
    let d = (b as usize).wrapping_sub(a as usize);
    d.wrapping_sub(na * sa) <= (na * sa + nb * sb).wrapping_neg()
}

/// Byte range of an array argument, for overlap checks.
#[inline]
pub(super) fn span<T>(p: *const T, n: usize) -> (usize, usize) {
    let start = p as usize;
    (
        start,
        start.saturating_add(n.saturating_mul(size_of::<T>())),
    )
}

/// Refuses an output array that overlaps any input array (it would alias a `&[T]`).
#[inline]
pub(super) fn disjoint(
    out: (usize, usize),
    out_name: &'static str,
    inputs: &[((usize, usize), &'static str)],
) -> Result<(), ArgError> {
    for ((s, e), name) in inputs {
        if out.0 < *e && *s < out.1 {
            return Err(ArgError::Overlap {
                out: out_name,
                input: name,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_comparison_tells_non_null_aligned_addresses() {
        for align in [1usize, 2, 4, 8, 16, 64, 4096] {
            let mut addrs: Vec<usize> = (0..3 * align + 3).collect();
            for top in [
                usize::MAX,
                usize::MAX - align + 1,
                usize::MAX & !(align - 1),
            ] {
                addrs.extend((0..align + 2).map(|k| top.wrapping_sub(k)));
            }
            addrs.extend([
                1usize << 63,
                (1 << 63) + 1,
                (1 << 62) + align,
                usize::MAX >> 1,
            ]);
            for a in addrs {
                let expected = a != 0 && a % align == 0;
                assert_eq!(
                    non_null_and_aligned(a, align),
                    expected,
                    "addr {a:#x}, align {align}"
                );
            }
        }
    }

    #[test]
    fn overlap_detection() {
        let a = [0u32; 4];
        let p = a.as_ptr();
        assert!(disjoint(span(p, 2), "o", &[(span(p.wrapping_add(2), 2), "i")]).is_ok());
        assert!(disjoint(span(p, 3), "o", &[(span(p.wrapping_add(2), 2), "i")]).is_err());
        assert!(disjoint(span(p, 0), "o", &[(span(p, 2), "i")]).is_ok());
    }

    /// The fast paths' array test accepts only what the checked path accepts, and (for arrays
    /// that do not wrap around the address space) all of it but the empty case.
    #[test]
    fn plain_arrays_agrees_with_the_checked_path() {
        let buf = [0u64; 64];
        let base = buf.as_ptr() as usize;
        for n in [0usize, 1, 2, 3, 5, 8, 17] {
            for off_a in (0..64).step_by(4) {
                for off_b in (0..64).step_by(4) {
                    let a = (base + off_a) as *const u32;
                    let b = (base + off_b) as *const f64;
                    // SAFETY: NULL, alignment and length are checked before any access, and the
                    // slices are never formed (only the checks run).
                    let checked = unsafe {
                        input(a, n, "a").is_ok()
                            && check(b, n, "b").is_ok()
                            && disjoint(span(b, n), "b", &[(span(a, n), "a")]).is_ok()
                    };
                    let fast = plain_arrays(a, b, n, true);
                    assert!(!fast || checked, "n {n}, a +{off_a}, b +{off_b}");
                    if n > 0 {
                        assert_eq!(fast, checked, "n {n}, a +{off_a}, b +{off_b}");
                    }
                    // SAFETY: as above.
                    let checked_any =
                        unsafe { input(a, n, "a").is_ok() } && check(b, n, "b").is_ok();
                    assert_eq!(plain_arrays(a, b, n, false), n > 0 && checked_any);
                }
            }
        }
        let a = buf.as_ptr() as *const u32;
        assert!(!plain_arrays(
            std::ptr::null::<u32>(),
            buf.as_ptr(),
            1,
            true
        ));
        assert!(!plain_arrays(a, std::ptr::null::<f64>(), 1, false));
        assert!(!plain_arrays(a, (base + 4) as *const f64, 1, false));
        assert!(!plain_arrays(a, buf.as_ptr(), usize::MAX / 8, false));
        assert!(!plain_arrays(a, buf.as_ptr(), usize::MAX, false));
    }

    /// [`plain_arrays2`] likewise, for lengths that differ.
    #[test]
    fn plain_arrays2_agrees_with_the_checked_path() {
        let buf = [0u64; 64];
        let base = buf.as_ptr() as usize;
        for na in [0usize, 1, 2, 5, 17] {
            for nb in [0usize, 1, 3, 8, 17] {
                for off_a in (0..64).step_by(4) {
                    for off_b in (0..64).step_by(4) {
                        let a = (base + off_a) as *const u32;
                        let b = (base + off_b) as *const f64;
                        // SAFETY: NULL, alignment and length are checked before any access,
                        // and the slices are never formed (only the checks run).
                        let checked = unsafe {
                            input(a, na, "a").is_ok()
                                && check(b, nb, "b").is_ok()
                                && disjoint(span(b, nb), "b", &[(span(a, na), "a")]).is_ok()
                        };
                        let fast = plain_arrays2(a, na, b, nb, true);
                        let at = format!("na {na}, nb {nb}, a +{off_a}, b +{off_b}");
                        assert!(!fast || checked, "{at}");
                        if na > 0 && nb > 0 {
                            assert_eq!(fast, checked, "{at}");
                        }
                        if na == nb {
                            assert_eq!(fast, plain_arrays(a, b, na, true), "{at}");
                        }
                    }
                }
            }
        }
        let a = buf.as_ptr() as *const u32;
        assert!(!plain_arrays2(
            std::ptr::null::<u32>(),
            1,
            buf.as_ptr(),
            1,
            false
        ));
        assert!(!plain_arrays2(a, 1, std::ptr::null::<f64>(), 1, false));
        assert!(!plain_arrays2(a, 1, (base + 4) as *const f64, 1, false));
        assert!(!plain_arrays2(a, 1, buf.as_ptr(), usize::MAX / 8, false));
        assert!(!plain_arrays2(a, usize::MAX / 4, buf.as_ptr(), 1, false));
    }

    /// [`PlainSeen::admits`] answers as [`plain_arrays`] whatever calls came before, and
    /// remembers only what it accepted; nothing seen yet, it admits only its own dangling
    /// arrays of length 0 (valid empty slices) beside what [`plain_arrays`] accepts.
    #[test]
    fn plain_seen_answers_as_plain_arrays() {
        let buf = [0u64; 16];
        let base = buf.as_ptr() as usize;
        let mut calls: Vec<(usize, usize, usize)> = Vec::new();
        for n in [0usize, 1, 2, 3, usize::MAX / 8] {
            for off_a in [0usize, 1, 4, 8, 16] {
                for off_b in [0usize, 4, 8, 24, 40] {
                    calls.push((base + off_a, base + off_b, n));
                }
            }
        }
        calls.extend([(0, base, 1), (base, 0, 1), (0, 0, 0), (4, 8, 0), (4, 8, 1)]);
        for disjoint_too in [true, false] {
            let mut seen = PlainSeen::none::<u32, f64>();
            let mut accepted = None;
            // Every call after every other: each answer depends on the one before.
            for &first in &calls {
                for &(a, b, n) in [first].iter().chain(&calls) {
                    let (pa, pb) = (a as *const u32, b as *const f64);
                    let expected = plain_arrays(pa, pb, n, disjoint_too)
                        || (accepted.is_none() && (a, b, n) == (4, 8, 0));
                    assert_eq!(
                        seen.admits(pa, pb, n, disjoint_too),
                        expected,
                        "a {a:#x} b {b:#x} n {n} disjoint_too {disjoint_too}"
                    );
                    if plain_arrays(pa, pb, n, disjoint_too) {
                        accepted = Some((a, b, n));
                    }
                    let remembered = accepted.unwrap_or((4, 8, 0));
                    assert_eq!(
                        seen,
                        PlainSeen {
                            a: remembered.0,
                            b: remembered.1,
                            n: remembered.2
                        }
                    );
                }
            }
        }
        assert_eq!(
            PlainSeen::none::<u32, f64>(),
            PlainSeen { a: 4, b: 8, n: 0 }
        );
    }

    /// Each refusal is worded as before the checks stopped building messages.
    #[test]
    fn refusals_are_described() {
        let a = [0u64; 2];
        // SAFETY: NULL with a length, a misaligned and an impossibly long pointer are refused
        // before any access.
        unsafe {
            let e = input::<u64>(std::ptr::null(), 3, "vr[]").unwrap_err();
            assert_eq!(String::from(e), "vr[] is NULL but its length is 3");
            let odd = (a.as_ptr() as *const u8).wrapping_add(1) as *const u64;
            let e = input(odd, 1, "value[]").unwrap_err();
            assert_eq!(String::from(e), "value[] is not aligned");
            let e = output(a.as_ptr() as *mut u64, usize::MAX / 4, "value[]").unwrap_err();
            assert_eq!(
                String::from(e),
                format!("value[]: length {} is impossibly large", usize::MAX / 4)
            );
            assert!(input::<u64>(std::ptr::null(), 0, "vr[]")
                .unwrap()
                .is_empty());
        }
        let p = a.as_ptr();
        let e = disjoint(span(p, 2), "o[]", &[(span(p, 1), "i[]")]).unwrap_err();
        assert_eq!(e.describe(), "o[] overlaps i[]");
    }
}
