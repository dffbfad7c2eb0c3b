#import oit/sort.wgsl
// The insertion sort (sort.wgsl describes the interface): each fragment is inserted into the
// sorted `keys` by shifting the farther ones back (`sort_insert_key`); once MAX_SORTED are kept,
// a fragment no nearer than the farthest kept one goes to the merged tail at once, and a nearer
// one evicts the farthest into it. Cheap for short lists; on a deep pixel every accepted fragment shifts about half the kept
// keys.

struct SortState {
    keys: array<vec3<u32>, MAX_SORTED>,
    kept: u32,
    // The fragments past the nearest MAX_SORTED, merged (sort.wgsl).
    tail: Tail,
}

fn sort_insert(state: ptr<function, SortState>, n: Node) {
    sort_insert_key(state, sort_key(n));
}

// Nothing is pending: every insert left `keys` sorted.
fn sort_finish(state: ptr<function, SortState>) {}
