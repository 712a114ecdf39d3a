//! The PostgreSQL server the tests use (`SWAYID_TEST_POSTGRES`, a libpq
//! URL; `.ci/run` starts the machine's server and sets it), each test in a
//! schema of its own that is dropped afterwards. Without a reachable server
//! a test says so and is skipped, except in CI (`CI=true`), where it fails.

use std::time::Duration;

/// The variable naming the test server.
pub const URL_VARIABLE: &str = "SWAYID_TEST_POSTGRES";

/// A schema of its own for one test, dropped (with everything in it) when
/// this is dropped.
pub struct TestSchema {
    pub url: String,
    pub name: String,
}

impl TestSchema {
    /// A fresh schema name on the test server, or `None` (after saying why)
    /// when no server is reachable outside CI. The schema itself is created
    /// by the first store that connects to it.
    pub fn new(test: &str) -> Option<TestSchema> {
        let url = match std::env::var(URL_VARIABLE) {
            Ok(url) if !url.is_empty() => url,
            _ => return unreachable(test, &format!("{URL_VARIABLE} is not set")),
        };
        if let Err(e) = blocking(&url, "SELECT 1") {
            return unreachable(test, &format!("{url}: {e}"));
        }
        let name = format!("swayid_test_{}", uuid::Uuid::new_v4().simple());
        Some(TestSchema { url, name })
    }

    /// `swayid serve` flags for this schema.
    pub fn serve_flags(&self) -> [&str; 2] {
        ["--db-schema", &self.name]
    }
}

impl Drop for TestSchema {
    fn drop(&mut self) {
        if let Err(e) = blocking(
            &self.url,
            &format!("DROP SCHEMA IF EXISTS {} CASCADE", self.name),
        ) {
            eprintln!("could not drop test schema {}: {e}", self.name);
        }
    }
}

fn unreachable(test: &str, why: &str) -> Option<TestSchema> {
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "{test}: no PostgreSQL for the tests in CI: {why}"
    );
    eprintln!("skipped {test}: no PostgreSQL reachable ({why}); set {URL_VARIABLE}=postgres://…");
    None
}

/// Runs one statement on its own connection, on a thread and runtime of its
/// own (so that it works from `Drop` inside a test's runtime too).
pub fn blocking(url: &str, sql: &str) -> Result<(), String> {
    let url = url.to_string();
    let sql = sql.to_string();
    std::thread::spawn(move || {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .map_err(|e| e.to_string())?;
        runtime.block_on(async move {
            let mut config: tokio_postgres::Config = url.parse().map_err(|e| format!("{e}"))?;
            config.connect_timeout(Duration::from_secs(3));
            let (client, connection) = config
                .connect(tokio_postgres::NoTls)
                .await
                .map_err(|e| e.to_string())?;
            let driver = tokio::spawn(connection);
            let result = client.batch_execute(&sql).await.map_err(|e| e.to_string());
            drop(client);
            let _ = driver.await;
            result
        })
    })
    .join()
    .map_err(|_| "the thread panicked".to_string())?
}
