//! naga_oil composers kept between compiles. Building a `Composer` compiles a dozen regular
//! expressions (5 ms here) and adding a common module parses it again; a save of `toon.wgsl`
//! changes neither. So each compile borrows a composer that already holds the common modules it
//! needs, adds only those whose text changed (naga_oil drops the modules that import a replaced
//! one, and they are added again), and gives it back when the compose succeeded. A compile that
//! fails or is abandoned past its budget keeps its composer: the next one starts afresh.
//!
//! The composers do not validate: the caller validates the composed module once (naga_oil would
//! validate it too, the same work twice).

use std::collections::BTreeMap;
use std::sync::Mutex;

use naga_oil::compose::{ComposableModuleDescriptor, Composer, ComposerError};

/// At most this many composers are kept (compiles that run at once each borrow one).
const KEPT: usize = 4;

/// A composer and the source of each common module it holds, by import name.
pub(super) struct Borrowed {
    pub composer: Composer,
    added: BTreeMap<String, String>,
}

static POOL: Mutex<Vec<Borrowed>> = Mutex::new(Vec::new());

/// A composer holding `modules` (name, path, source; in dependency order): one from the pool
/// with only the changed modules added again, or a new one. On an error, the module that failed.
pub(super) fn borrow<'m>(
    modules: impl IntoIterator<Item = (&'m str, &'m str, &'m str)>,
) -> Result<Borrowed, Box<(Borrowed, ComposerError)>> {
    let kept = POOL.lock().ok().and_then(|mut pool| pool.pop());
    let mut borrowed = kept.unwrap_or_else(|| Borrowed {
        composer: Composer::non_validating(),
        added: BTreeMap::new(),
    });
    for (name, path, source) in modules {
        let held = borrowed.composer.contains_module(name)
            && borrowed.added.get(name).is_some_and(|s| s == source);
        if held {
            continue;
        }
        borrowed.added.remove(name);
        let added = borrowed
            .composer
            .add_composable_module(ComposableModuleDescriptor {
                source,
                file_path: path,
                ..Default::default()
            });
        if let Err(e) = added {
            return Err(Box::new((borrowed, e)));
        }
        borrowed.added.insert(name.to_string(), source.to_string());
    }
    Ok(borrowed)
}

/// Returns a composer whose last compose succeeded to the pool.
pub(super) fn give_back(borrowed: Borrowed) {
    if let Ok(mut pool) = POOL.lock()
        && pool.len() < KEPT
    {
        pool.push(borrowed);
    }
}
