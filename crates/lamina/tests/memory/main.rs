//! Tests that measure the memory of the whole process (resident set, GPU allocator reports):
//! their own binary, so that no other test allocates beside them, and serialised by
//! [`one_at_a_time`].

#[path = "../gpu/common/mod.rs"]
mod common;
mod gi_memory;
mod soak;

/// Holds the lock that keeps the memory tests from running beside each other.
pub fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}
