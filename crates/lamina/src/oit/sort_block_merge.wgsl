#import oit/sort.wgsl
// The block merge sort (sort.wgsl describes the interface), after Knowles, Leach and Zambetta's
// register-block sort for deep OIT lists. It is adaptive: the first SORT_INSERT_BELOW fragments
// of a pixel are insertion-sorted as in sort_insertion.wgsl (short lists cost what they cost
// there); after that, fragments are gathered into a block of SORT_BLOCK keys; a full block is sorted by a fixed sorting network (19 compare-exchanges, depth 6) and
// merged backwards into the sorted `keys`, where anything that would land past MAX_SORTED is
// merged into the tail (sort.wgsl, `sort_evict`). A deep pixel then moves each kept key once per block of 8 fragments rather than
// shifting half the kept keys for every fragment, and keeps exactly the nearest MAX_SORTED keys,
// in the same order, as the insertion sort does.
//
// The block only ever uses constant indices, so a compiler can keep it in registers: a key
// enters by shifting the block up one place (block[0] is the newest), and the merge consumes
// block[7] and shifts the block down. Empty places hold vec3(0), which is no greater than any
// key, so a sorted partial block of m keys has them in block[8 - m ..]: the merge reads only
// those, and a zero key (were there one) would be indistinguishable from its padding anyway.

const SORT_BLOCK: u32 = 8u;
// Keys kept before the block path starts: below this an insertion shifts few keys, and the
// network and merge of a block cost more than they save.
const SORT_INSERT_BELOW: u32 = 16u;

struct SortState {
    // The kept keys, nearest first, and how many there are.
    keys: array<vec3<u32>, MAX_SORTED>,
    kept: u32,
    // Keys not yet merged into `keys`: `pending` of them, the newest in block[0].
    block: array<vec3<u32>, SORT_BLOCK>,
    pending: u32,
    // The fragments past the nearest MAX_SORTED, merged (sort.wgsl).
    tail: Tail,
}

fn sort_insert(state: ptr<function, SortState>, n: Node) {
    let key = sort_key(n);
    // Nothing is pending while fewer than SORT_INSERT_BELOW are kept: the block path starts
    // only once that many are, and `kept` never shrinks.
    if (*state).kept < SORT_INSERT_BELOW {
        sort_insert_key(state, key);
        return;
    }
    // Not nearer than the farthest of MAX_SORTED kept keys: it can never be kept.
    if (*state).kept == MAX_SORTED && !key_less(key, (*state).keys[MAX_SORTED - 1u]) {
        sort_evict(state, key);
        return;
    }
    (*state).block[7] = (*state).block[6];
    (*state).block[6] = (*state).block[5];
    (*state).block[5] = (*state).block[4];
    (*state).block[4] = (*state).block[3];
    (*state).block[3] = (*state).block[2];
    (*state).block[2] = (*state).block[1];
    (*state).block[1] = (*state).block[0];
    (*state).block[0] = key;
    (*state).pending += 1u;
    if (*state).pending == SORT_BLOCK {
        sort_merge_block(state);
    }
}

// Merges any pending keys, so that `keys[0 .. kept]` is the pixel's sorted nearest keys.
fn sort_finish(state: ptr<function, SortState>) {
    if (*state).pending > 0u {
        sort_merge_block(state);
    }
}

// Orders b[i] before b[j].
fn sort_exchange(b: ptr<function, array<vec3<u32>, SORT_BLOCK>>, i: u32, j: u32) {
    let x = (*b)[i];
    let y = (*b)[j];
    let swap = key_less(y, x);
    (*b)[i] = select(x, y, swap);
    (*b)[j] = select(y, x, swap);
}

// Sorts the block with an optimal 8-key network, then merges its `pending` keys into `keys`
// from the far end, merging whatever falls past MAX_SORTED into the tail, and empties the block.
fn sort_merge_block(state: ptr<function, SortState>) {
    var b = (*state).block;
    sort_exchange(&b, 0u, 2u);
    sort_exchange(&b, 1u, 3u);
    sort_exchange(&b, 4u, 6u);
    sort_exchange(&b, 5u, 7u);
    sort_exchange(&b, 0u, 4u);
    sort_exchange(&b, 1u, 5u);
    sort_exchange(&b, 2u, 6u);
    sort_exchange(&b, 3u, 7u);
    sort_exchange(&b, 0u, 1u);
    sort_exchange(&b, 2u, 3u);
    sort_exchange(&b, 4u, 5u);
    sort_exchange(&b, 6u, 7u);
    sort_exchange(&b, 2u, 4u);
    sort_exchange(&b, 3u, 5u);
    sort_exchange(&b, 1u, 4u);
    sort_exchange(&b, 3u, 6u);
    sort_exchange(&b, 1u, 2u);
    sort_exchange(&b, 3u, 4u);
    sort_exchange(&b, 5u, 6u);
    let kept = (*state).kept;
    let m = (*state).pending;
    // i: kept keys not yet placed; j: block keys not yet placed (the farthest is b[7]).
    var i = kept;
    var j = m;
    while j > 0u {
        let w = i + j - 1u;
        let top = b[7];
        if i > 0u && key_less(top, (*state).keys[i - 1u]) {
            if w < MAX_SORTED {
                (*state).keys[w] = (*state).keys[i - 1u];
            } else {
                sort_evict(state, (*state).keys[i - 1u]);
            }
            i -= 1u;
        } else {
            if w < MAX_SORTED {
                (*state).keys[w] = top;
            } else {
                sort_evict(state, top);
            }
            b[7] = b[6];
            b[6] = b[5];
            b[5] = b[4];
            b[4] = b[3];
            b[3] = b[2];
            b[2] = b[1];
            b[1] = b[0];
            b[0] = vec3<u32>(0u);
            j -= 1u;
        }
    }
    (*state).block = array<vec3<u32>, SORT_BLOCK>();
    (*state).kept = min(kept + m, MAX_SORTED);
    (*state).pending = 0u;
}
