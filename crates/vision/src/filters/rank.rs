//! The k-th smallest of a set of 8-bit values (an order statistic: median, quartile), by
//! counting instead of partitioning.
//!
//! Design choices:
//! - **Two-level histogram.** The values are counted into 16 coarse bins by their high nibble;
//!   the bin that holds rank `k` is found, and only its values are counted again by their low
//!   nibble. Two passes over the values and two scans of 16 counters, with no data-dependent
//!   swaps.
//! - **Exact**: the answer is the value `select_nth_unstable(k)` would put at `k` (the property
//!   test checks it), so it stands for a sort wherever the pipeline ranks bytes (the quartile of
//!   a block cut by the picture's edge, the typical offset of the paper estimates).
//! - Written by hand: no crate offers a counting selection on bytes; it is a few lines.

/// The value of rank `k` (0-based) among `values`, as if they were sorted ascending.
///
/// # Panics
/// When `k >= values.len()`.
pub(crate) fn kth_smallest(values: &[u8], k: usize) -> u8 {
    assert!(k < values.len(), "rank {k} of {} values", values.len());
    let mut coarse = [0u32; 16];
    for &v in values {
        coarse[(v >> 4) as usize] += 1;
    }
    let mut below = 0usize;
    let mut bin = 0usize;
    for (i, &c) in coarse.iter().enumerate() {
        if below + c as usize > k {
            bin = i;
            break;
        }
        below += c as usize;
    }
    let mut fine = [0u32; 16];
    for &v in values {
        if (v >> 4) as usize == bin {
            fine[(v & 15) as usize] += 1;
        }
    }
    let mut rest = k - below;
    for (j, &c) in fine.iter().enumerate() {
        if rest < c as usize {
            return (bin << 4 | j) as u8;
        }
        rest -= c as usize;
    }
    unreachable!("the counts of bin {bin} add up to more than the rank left")
}

#[cfg(test)]
mod tests {
    use super::kth_smallest;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn matches_sorting(values in prop::collection::vec(any::<u8>(), 1..300), pick in any::<prop::sample::Index>()) {
            let k = pick.index(values.len());
            let mut sorted = values.clone();
            sorted.sort_unstable();
            prop_assert_eq!(kth_smallest(&values, k), sorted[k]);
        }

        #[test]
        fn matches_sorting_on_few_levels(values in prop::collection::vec(14u8..19, 1..100), pick in any::<prop::sample::Index>()) {
            // Values around a coarse-bin boundary (15 | 16), many repeated.
            let k = pick.index(values.len());
            let mut sorted = values.clone();
            sorted.sort_unstable();
            prop_assert_eq!(kth_smallest(&values, k), sorted[k]);
        }
    }

    #[test]
    fn extremes_and_median() {
        let v = [9u8, 255, 0, 17, 16, 15];
        assert_eq!(kth_smallest(&v, 0), 0);
        assert_eq!(kth_smallest(&v, 5), 255);
        assert_eq!(kth_smallest(&v, 3), 16);
    }

    #[test]
    #[should_panic(expected = "rank 3 of 3 values")]
    fn rank_out_of_range_panics() {
        kth_smallest(&[1, 2, 3], 3);
    }
}
