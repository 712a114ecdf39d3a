//! Server memory per in-flight recording upload, measured in process: the
//! real `swayid::service::serve` on a loopback port with a fresh SQLite
//! file, driven by a client in the same process, with a counting global
//! allocator. After a few warm-up uploads (the blocking pool's threads, the
//! FFT plans, SQLite's page cache and the allocator are then set up), the
//! peak of live heap bytes above the level before one more upload is that
//! upload's in-flight memory, counted for Rust's allocations (the body, the
//! parsed series, the FRF, the stored form, the cached entry) and, apart,
//! for SQLite's own (`sqlite3_memory_highwater`: the bound BLOBs, the
//! record, the dirty pages), both against the decoded signal size (2 × 8
//! bytes per sample). The client's request body is made before the count
//! starts and handed over without a copy (`Bytes`), so what is counted is
//! the server's.
//!
//!   upload_memory [--warmup 3] [--repeat 5]
//!
//! Not a test: it measures. Part of the `swayid-bench` crate.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use swayid::service::{AppState, ServiceConfig};
use swayid::store::SqliteStore;
use swayid_core::anthropometrics::{BodySize, Subject};
use swayid_core::app::simulation::SimulationRequest;

/// The system allocator, counting live bytes and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(bytes: usize) {
    let live = LIVE.fetch_add(bytes, Ordering::Relaxed) + bytes;
    PEAK.fetch_max(live, Ordering::Relaxed);
}

// SAFETY: every call is passed to the system allocator unchanged; only
// the counters are added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        grew(layout.size());
        // SAFETY: the caller's contract is the system allocator's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        grew(layout.size());
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // Counted as the new block allocated before the old one is freed,
        // which is what a moving realloc holds at its peak.
        grew(new_size);
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// SQLite's own allocations (they do not go through Rust's allocator):
/// bytes in use, and the peak since the last reset.
fn sqlite_memory(reset_peak: bool) -> (i64, i64) {
    // SAFETY: both are thread-safe SQLite calls without pointers.
    unsafe {
        (
            rusqlite::ffi::sqlite3_memory_used(),
            rusqlite::ffi::sqlite3_memory_highwater(i32::from(reset_peak)),
        )
    }
}

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() {
    let mut warmup = 3usize;
    let mut repeat = 5usize;
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let value = args.next().unwrap_or_default();
        match flag.as_str() {
            "--warmup" => warmup = value.parse().expect("--warmup N"),
            "--repeat" => repeat = value.parse().expect("--repeat N"),
            other => panic!("unknown flag {other}; allowed: --warmup, --repeat"),
        }
    }

    // The recording of `http_latency`: prts-80 at 1 kHz, 6 periods = 2 min.
    let mut request = SimulationRequest::new(Subject::Size(BodySize {
        mass_kg: 75.0,
        height_m: 1.8,
    }));
    request.sample_rate_hz = 1000.0;
    request.cycles = 6;
    request.noise_torque_rms_nm = 2.0;
    request.seed = 7;
    let recording = request
        .run(&swayid_core::cancel::Cancel::never())
        .expect("simulation")
        .recording;
    let json = bytes::Bytes::from(serde_json::to_vec(&recording).expect("JSON"));
    let stimulus = recording.stimulus.clone().expect("simulated stimulus");
    let rows = bytes::Bytes::from(
        stimulus
            .iter()
            .zip(&recording.response)
            .flat_map(|(s, r)| [*s, *r])
            .flat_map(f64::to_le_bytes)
            .collect::<Vec<u8>>(),
    );
    let decoded = rows.len() as f64;

    let dir = std::env::temp_dir().join(format!("swayid-upload-memory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    let store = SqliteStore::open(dir.join("bench.db")).expect("SQLite store");
    let state = AppState::new(Arc::new(store), ServiceConfig::default());
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
        .await
        .expect("loopback port");
    let addr = listener.local_addr().expect("bound address");
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(swayid::service::serve(listener, state, async move {
        let _ = stopped.await;
    }));

    let http = reqwest::Client::new();
    let base = format!("http://{addr}");
    let binary_url = format!(
        "{base}/v1/recordings?format=f64le&columns=stimulus,response&sample_rate_hz={}&preset=prts-80&mass_kg=75&height_m=1.8",
        recording.sample_rate_hz
    );
    let post = |url: String, content_type: &'static str, body: bytes::Bytes| {
        let http = &http;
        async move {
            let response = http
                .post(url)
                .header("content-type", content_type)
                .body(body)
                .send()
                .await
                .expect("POST");
            assert_eq!(response.status(), 201);
            let _ = response.bytes().await;
        }
    };
    println!(
        "recording: {} samples × 2 at {} Hz; decoded {:.2} MB, JSON {:.2} MB; peak above the level before one upload, after {warmup} warm-up uploads of each kind, {repeat} uploads each:",
        recording.response.len(),
        recording.sample_rate_hz,
        decoded / 1e6,
        json.len() as f64 / 1e6
    );
    for (name, url, content_type, body) in [
        (
            "binary (f64le)",
            binary_url.clone(),
            "application/octet-stream",
            rows.clone(),
        ),
        (
            "JSON",
            format!("{base}/v1/recordings"),
            "application/json",
            json.clone(),
        ),
    ] {
        for _ in 0..warmup {
            post(url.clone(), content_type, body.clone()).await;
        }
        let (mut rust, mut sqlite) = (Vec::new(), Vec::new());
        for _ in 0..repeat {
            let before = LIVE.load(Ordering::Relaxed);
            PEAK.store(before, Ordering::Relaxed);
            let (sqlite_before, _) = sqlite_memory(true);
            post(url.clone(), content_type, body.clone()).await;
            rust.push((PEAK.load(Ordering::Relaxed) - before) as f64);
            let (_, sqlite_peak) = sqlite_memory(false);
            sqlite.push((sqlite_peak - sqlite_before) as f64);
        }
        let median = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let (rust, sqlite) = (median(rust), median(sqlite));
        let body_bytes = body.len() as f64;
        println!(
            "{name:<15} Rust heap +{:.2} MB = {:.2} × decoded ({:.2} × decoded beyond the {:.2} MB body); SQLite +{:.2} MB = {:.2} ×; together {:.2} × decoded ({:.2} × beyond the body)",
            rust / 1e6,
            rust / decoded,
            (rust - body_bytes) / decoded,
            body_bytes / 1e6,
            sqlite / 1e6,
            sqlite / decoded,
            (rust + sqlite) / decoded,
            (rust + sqlite - body_bytes) / decoded,
        );
    }
    let _ = stop.send(());
    let _ = server.await;
    let _ = std::fs::remove_dir_all(&dir);
}
