//! Index sorts of the eigenvalues (insertion sorts: `n` is the row count, 15 for the hand).

/// `order = 0..n` sorted by `key` descending, ties in index order (as
/// [`sort_indices`]`(.., true)`): the ascending sort reversed, then each run of equal keys
/// turned back, because the last update leaves `key` nearly ascending (its roots ascend,
/// the deflated poles follow), where the ascending insertion sort moves little and the
/// descending one moves every entry to the front.
#[inline(always)]
pub(super) fn sort_indices_descending(order: &mut [usize], key: &[f64]) {
    sort_indices(order, key, false);
    order.reverse();
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && key[order[end]] == key[order[start]] {
            end += 1;
        }
        order[start..end].reverse();
        start = end;
    }
}

/// `order = 0..n` sorted by `key` (ascending, or descending), by insertion: `n` is the
/// row count (15 for the hand), where this beats the general sort's setup; ties keep the
/// index order, so the result is deterministic. `key` is finite (checked on input).
#[inline(always)]
pub(super) fn sort_indices(order: &mut [usize], key: &[f64], descending: bool) {
    for (i, o) in order.iter_mut().enumerate() {
        *o = i;
    }
    for i in 1..order.len() {
        let item = order[i];
        let k = key[item];
        let mut j = i;
        while j > 0 {
            let prev = key[order[j - 1]];
            let before = if descending { prev < k } else { prev > k };
            if !before {
                break;
            }
            order[j] = order[j - 1];
            j -= 1;
        }
        order[j] = item;
    }
}
