//! glibc malloc settings for the long-running daemon, applied before the runtime starts.
//!
//! Why: with glibc's defaults the daemon's resident memory grew by ≈ 9 MB over a one-hour
//! replay (anonymous 36 / 43 / 45 MB at 10 / 50 / 90 %) while its live heap stayed flat
//! (heaptrack: 29–31 MB). Two defaults cause it: (1) one malloc arena per thread that ever
//! allocates (up to 8 × cores), each keeping the freed pages of its own high-water mark; tokio's
//! blocking threads come and go, so arenas accumulate; (2) the dynamic mmap threshold: freeing a
//! large mmapped buffer raises the threshold, so later large buffers (the 1–2 MB analysis rings,
//! event windows) come from the arenas and fragment them instead of going back to the kernel
//! on free. Measured (release, `SECONDS=3600 cargo test --release --test it serve_perf -- --ignored
//! --nocapture`, 2026-12-20, anonymous RSS at 10 / 50 / 90 %): defaults 36 / 43 / 45 MB;
//! `M_MMAP_THRESHOLD` = 128 KiB 35 / 40 / 41; `M_ARENA_MAX` = 1 33 / 35 / 36; both (threshold
//! 128 KiB, 2 arenas) 31 / 35 / 34. Both are set, with 2 arenas (one per core). A variable of
//! glibc's own in the environment (`MALLOC_ARENA_MAX`, `MALLOC_MMAP_THRESHOLD_`, or
//! `GLIBC_TUNABLES`) wins: the setting is then left as the user made it.
//!
//! The cost is CPU in an accelerated replay: the one-hour 16-sensor replay used 7.3–8.0 CPU-s
//! with these settings against 5.7–6.3 with glibc's defaults (650–715× against 830–940× real
//! time, measured alternately on the same machine; the fixed mmap threshold is most of it: every
//! large buffer is a fresh mapping). Live, the daemon uses a few % of a core, where this does not
//! matter; for a fast archive replay, start it with `GLIBC_TUNABLES=` (empty) to keep glibc's
//! defaults. Memory for a daemon that runs for months was chosen over replay speed.
//!
//! Only on Linux with glibc; elsewhere [`tune`] does nothing.
//!
//! # Memory and malloc
//!
//! `metrovib serve` sets `M_ARENA_MAX` = 2 and `M_MMAP_THRESHOLD` = 128 KiB before its threads
//! start; glibc's own environment variables win (`GLIBC_TUNABLES= metrovib serve …` keeps glibc's
//! defaults). Without them glibc kept freed pages in one arena per thread (tokio's blocking
//! threads come and go) and raised its mmap threshold dynamically, so large analysis buffers
//! fragmented the arenas. One-hour replay, anonymous RSS at 10 / 50 / 90 %: glibc defaults
//! 36 / 43 / 45 MB; threshold only 35 / 40 / 41; one arena only 33 / 35 / 36; both (environment)
//! 31 / 35 / 34; both (in the daemon) 31 / 33 / 35 MB. Three-hour file: anonymous 41 / 47 / 49,
//! file-backed 20 / 20 / 20 MB.
//!
//! The cost is replay speed: measured alternately, the one-hour replay took 7.3–8.0 CPU-s with
//! these settings against 5.7–6.3 CPU-s with glibc's defaults (the fixed mmap threshold is most
//! of it: per event, buffers above 128 KiB are mapped, faulted in and unmapped anew — the zstd
//! context, two 266 KB transforms in `apply_weighting` (realfft's `make_input_vec` /
//! `make_output_vec`), Bluestein scratch (168 KB) and the Hann window (151 KB) of the
//! single-window event spectrum). Reusing them per thread would remove most of the 1.0–1.3 s of
//! system time without giving up the flat memory; not done. Live, the daemon uses a few % of a
//! core, so memory stability for a daemon that runs for months was chosen over archive-replay
//! speed.
//!
//! No retained growth: heaptrack of the one-hour replay shows the live heap at ≈ 29.5 MB after
//! the first minutes and ≈ 31 MB near the end, but killed (`kill -9`) 5 s after its sources
//! ended the daemon holds 20.94 MB of live heap after a 20-minute replay and 20.96 MB after a
//! 60-minute one. The in-flight part that rises during a run (≈ 1.5 MB over the hour; the larger
//! MCAP index of a longer file, ≈ 4.5 MB per hour of recording, is there from the start) was not
//! identified further. Not kept: `malloc_trim(0)` once a second (no effect), mimalloc
//! (84 / 94 / 101 MB with its defaults; flat only with `MIMALLOC_PURGE_DELAY=0
//! MIMALLOC_ARENA_EAGER_COMMIT=0`).

/// Arenas for the whole process: one per core of the reference 2-core machine.
pub const ARENA_MAX: i32 = 2;
/// Allocations at least this large are mmapped and returned to the kernel when freed, bytes.
/// 128 KiB is glibc's initial value; fixing it stops the dynamic raise.
pub const MMAP_THRESHOLD_BYTES: i32 = 128 * 1024;

/// Applies the settings (call before any thread is started). Returns what was set, for the
/// start-up log line; empty when the environment decides or the platform is not glibc.
pub fn tune() -> Vec<String> {
    let mut set = Vec::new();
    if std::env::var_os("GLIBC_TUNABLES").is_some() {
        return set;
    }
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        let mut apply = |env: &str, param: libc::c_int, value: libc::c_int, name: &str| {
            if std::env::var_os(env).is_some() {
                return;
            }
            // SAFETY: mallopt takes two integers, has no memory-safety preconditions and is
            // documented thread-safe; it is called here before the runtime's threads exist.
            #[allow(unsafe_code)]
            let ok = unsafe { libc::mallopt(param, value) } == 1;
            if ok {
                set.push(format!("{name}={value}"));
            }
        };
        apply("MALLOC_ARENA_MAX", libc::M_ARENA_MAX, ARENA_MAX, "arena_max");
        apply(
            "MALLOC_MMAP_THRESHOLD_",
            libc::M_MMAP_THRESHOLD,
            MMAP_THRESHOLD_BYTES,
            "mmap_threshold",
        );
    }
    set
}
