//! Loader warnings: what a file asks for that Lamina does not do (or reads in a way the file may
//! not mean), said out loud instead of dropped silently.
//!
//! A loader calls [`warn`] with a sentence that names the thing (the material, texture or
//! extension) and what Lamina does instead. By default the sentence is printed to stderr as
//! `warning: <sentence>`, the way the CLI prints its own warnings. Code that wants the warnings
//! itself (a viewer showing them, a test checking them) runs the load inside
//! [`collect_warnings`]: while it runs, the warnings of this thread are collected and returned
//! instead of printed.
//!
//! A warning never stops a load: what the file asked for is replaced by the fallback the
//! sentence names. What cannot be replaced is an error ([`crate::Error`]).

use std::cell::RefCell;

thread_local! {
    /// The collectors of the [`collect_warnings`] calls running on this thread, innermost last.
    static COLLECTORS: RefCell<Vec<Vec<String>>> = const { RefCell::new(Vec::new()) };
}

/// Reports one warning: collected by the innermost running [`collect_warnings`] of this thread,
/// else printed to stderr as `warning: <message>`.
pub(crate) fn warn(message: impl Into<String>) {
    let message = message.into();
    let unclaimed = COLLECTORS.with(|c| match c.borrow_mut().last_mut() {
        Some(list) => {
            list.push(message);
            None
        }
        None => Some(message),
    });
    if let Some(message) = unclaimed {
        eprintln!("warning: {message}");
    }
}

/// Runs `f` and returns its result with the loader warnings it raised on this thread, in order
/// (they are not printed). Calls nest: an inner call takes the warnings raised inside it.
///
/// ```
/// let (meshes, warnings) = lamina_core::scene::collect_warnings(|| {
///     lamina_core::scene::load_obj_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", None)
/// });
/// assert_eq!(meshes.unwrap().len(), 1);
/// assert!(warnings.is_empty());
/// ```
pub fn collect_warnings<T>(f: impl FnOnce() -> T) -> (T, Vec<String>) {
    /// Pops this call's collector even when `f` panics, so the thread's stack stays balanced.
    struct Pop;
    impl Drop for Pop {
        fn drop(&mut self) {
            COLLECTORS.with(|c| {
                c.borrow_mut().pop();
            });
        }
    }
    COLLECTORS.with(|c| c.borrow_mut().push(Vec::new()));
    let pop = Pop;
    let out = f();
    let warnings = COLLECTORS.with(|c| c.borrow_mut().last_mut().map(std::mem::take));
    drop(pop);
    (out, warnings.unwrap_or_default())
}

/// The warnings of one load, each said once: a file that repeats a problem (every primitive
/// using the same unsupported extension) gets one line for it.
#[derive(Default)]
pub(crate) struct Once {
    said: std::collections::HashSet<String>,
}

impl Once {
    /// [`warn`]s `message` unless this load already said it.
    pub(crate) fn warn(&mut self, message: impl Into<String>) {
        let message = message.into();
        if self.said.insert(message.clone()) {
            warn(message);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warnings_are_collected_in_order_and_calls_nest() {
        let (((), inner), outer) = collect_warnings(|| {
            warn("first");
            let inner = collect_warnings(|| warn("inner"));
            warn("second");
            inner
        });
        assert_eq!(inner, vec!["inner".to_owned()]);
        assert_eq!(outer, vec!["first".to_owned(), "second".to_owned()]);
        // Nothing is left on the stack: a fresh call starts empty.
        assert!(collect_warnings(|| ()).1.is_empty());
    }

    #[test]
    fn once_says_each_message_once() {
        let ((), said) = collect_warnings(|| {
            let mut once = Once::default();
            once.warn("a");
            once.warn("b");
            once.warn("a");
        });
        assert_eq!(said, vec!["a".to_owned(), "b".to_owned()]);
    }
}
