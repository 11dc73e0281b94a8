//! The test binary's allocator: the system's, counting each thread's live bytes so a
//! fuzz input's peak can be checked, and refusing (after saving the input) one input's
//! allocation beyond [`MEMORY_CAP`] instead of letting it take the machine down.

use super::driver::{save, Current};
use super::MEMORY_CAP;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::{Cell, RefCell};
use std::io::Write;
use std::sync::{Arc, Mutex};

struct Counting;

#[global_allocator]
static ALLOCATOR: Counting = Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
    /// The live bytes above which this thread's allocations are refused.
    static CAP: Cell<isize> = const { Cell::new(isize::MAX) };
    static WATCHED: RefCell<Option<Arc<Mutex<Current>>>> = const { RefCell::new(None) };
}

/// Records `n` more bytes; returns false (after saving the input) past the cap.
fn grow(n: usize) -> bool {
    let over = LIVE
        .try_with(|live| {
            let now = live.get().saturating_add(n as isize);
            if now > CAP.with(Cell::get) {
                return true;
            }
            live.set(now);
            PEAK.with(|p| p.set(p.get().max(now)));
            false
        })
        .unwrap_or(false);
    if over {
        last_words(n);
    }
    !over
}

fn shrink(n: usize) {
    let _ = LIVE.try_with(|live| live.set(live.get() - n as isize));
}

/// Saves the input that asked for too much; the allocation then fails and aborts.
fn last_words(n: usize) {
    CAP.with(|c| c.set(isize::MAX));
    let _ = WATCHED.try_with(|w| {
        if let Some(cur) = w.borrow().as_ref() {
            if let Ok(cur) = cur.try_lock() {
                let path = save(cur.target, cur.ext, &cur.label, &cur.input);
                // Straight to the stream: the test harness's capture dies with the process.
                let _ = writeln!(
                    std::io::stderr(),
                    "fuzz {}: {} asked for {n} more bytes with {} MiB allocated; input saved to {}",
                    cur.target,
                    cur.label,
                    LIVE.with(Cell::get) >> 20,
                    path.display()
                );
            }
        }
    });
}

/// Allocates `size` bytes with `alloc` if the budget allows, giving them back if it fails.
fn within_budget(size: usize, alloc: impl FnOnce() -> *mut u8) -> *mut u8 {
    if !grow(size) {
        return std::ptr::null_mut();
    }
    let p = alloc();
    if p.is_null() {
        shrink(size);
    }
    p
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        within_budget(layout.size(), || System.alloc(layout))
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        within_budget(layout.size(), || System.alloc_zeroed(layout))
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        shrink(layout.size());
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let old = layout.size();
        if new_size > old && !grow(new_size - old) {
            return std::ptr::null_mut();
        }
        let p = System.realloc(ptr, layout, new_size);
        if p.is_null() {
            if new_size > old {
                shrink(new_size - old);
            }
        } else if new_size < old {
            shrink(old - new_size);
        }
        p
    }
}

/// Makes this thread's allocator save `current`'s input if it ever asks for too much.
pub(super) fn watch(current: Arc<Mutex<Current>>) {
    WATCHED.with(|w| *w.borrow_mut() = Some(current));
}

/// Starts counting one input: resets the peak and caps what it may hold.
pub(super) fn start(input_len: usize) -> isize {
    let live = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(live));
    let cap = MEMORY_CAP.saturating_add(input_len.saturating_mul(64));
    CAP.with(|c| c.set(live.saturating_add(cap as isize)));
    live
}

/// Stops counting; returns the most the input held at once beyond `before`.
pub(super) fn stop(before: isize) -> usize {
    CAP.with(|c| c.set(isize::MAX));
    (PEAK.with(Cell::get) - before).max(0) as usize
}
