//! `swayid token create|list|revoke`: the access tokens of a database, for
//! `swayid serve --auth tokens`. Tokens are managed here only, never over
//! HTTP. `create` prints the new token once (stdout, alone on its line);
//! only its id, scope, label and a salted hash are stored.

use anyhow::Context;
use clap::{Args, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use swayid::auth::{self, Scope, MAX_TOKEN_LABEL_CHARS};
use swayid::store::postgres::{check_schema_name, is_postgres_url, redacted, DEFAULT_POOL_SIZE};
use swayid::store::{NewToken, PgStore, SqliteStore, Store, StoreError};

#[derive(Debug, Args)]
pub struct TokenArgs {
    #[command(subcommand)]
    pub command: TokenCommand,
}

#[derive(Debug, Subcommand)]
pub enum TokenCommand {
    /// Make a new token and print it (once: it cannot be shown again).
    Create(CreateArgs),
    /// List the tokens (id, scope, label, created, revoked); never secrets.
    List(DbArgs),
    /// Revoke a token by its id: it authorises nothing from then on.
    Revoke(RevokeArgs),
}

#[derive(Debug, Args)]
pub struct DbArgs {
    /// The database `swayid serve --db` uses (created if missing): a SQLite
    /// file or a PostgreSQL URL.
    #[arg(long, default_value = "./swayid.db")]
    pub db: PathBuf,
    /// PostgreSQL only: the schema `swayid serve --db-schema` uses.
    #[arg(long = "db-schema", value_name = "NAME", value_parser = schema_name)]
    pub db_schema: Option<String>,
}

/// `--db-schema`: a name that needs no quoting in SQL.
fn schema_name(text: &str) -> Result<String, String> {
    check_schema_name(text).map(|()| text.to_string())
}

#[derive(Debug, Args)]
pub struct CreateArgs {
    /// What the token may do: read (GET, /metrics), write (also POST) or
    /// admin (also DELETE).
    #[arg(long, value_parser = parse_scope)]
    pub scope: Scope,
    /// Who or what the token is for (at most 256 characters).
    #[arg(long)]
    pub label: Option<String>,
    #[command(flatten)]
    pub db: DbArgs,
}

#[derive(Debug, Args)]
pub struct RevokeArgs {
    /// The token's id (the 16 hex digits after `swayid_`, as `list` shows).
    pub id: String,
    #[command(flatten)]
    pub db: DbArgs,
}

fn parse_scope(text: &str) -> Result<Scope, String> {
    Scope::parse(text).ok_or_else(|| {
        format!(
            "{text:?} is not a scope; allowed: {}",
            Scope::NAMES.join(", ")
        )
    })
}

/// The store of one command and the runtime its calls run on (one for the
/// whole command: a PostgreSQL pool's connections live on it).
struct Db {
    runtime: tokio::runtime::Runtime,
    store: Box<dyn Store>,
}

impl Db {
    /// Runs one store call to completion (the store is async; the CLI is not).
    fn block_on<T>(&self, future: swayid::store::StoreFuture<'_, T>) -> Result<T, StoreError> {
        self.runtime.block_on(future)
    }
}

fn open(db: &DbArgs) -> anyhow::Result<Db> {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    let url = db.db.to_string_lossy().into_owned();
    let store: Box<dyn Store> = if is_postgres_url(&url) {
        Box::new(
            runtime
                .block_on(PgStore::connect(
                    &url,
                    db.db_schema.as_deref(),
                    DEFAULT_POOL_SIZE,
                ))
                .context("connecting to PostgreSQL")?,
        )
    } else {
        if db.db_schema.is_some() {
            anyhow::bail!(
                "--db-schema is for a PostgreSQL --db (postgres://…); {} is a SQLite file",
                db.db.display()
            );
        }
        Box::new(
            SqliteStore::open(&db.db)
                .with_context(|| format!("opening database {}", db.db.display()))?,
        )
    };
    Ok(Db { runtime, store })
}

pub fn run(args: TokenArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        TokenCommand::Create(args) => create(args),
        TokenCommand::List(args) => list(args),
        TokenCommand::Revoke(args) => revoke(args),
    }
}

fn create(args: CreateArgs) -> anyhow::Result<ExitCode> {
    if let Some(label) = &args.label {
        let chars = label.chars().count();
        if chars > MAX_TOKEN_LABEL_CHARS {
            anyhow::bail!("--label: {chars} characters; allowed: at most {MAX_TOKEN_LABEL_CHARS}");
        }
    }
    let db = open(&args.db)?;
    let new = auth::new_token()?;
    let stored = db
        .block_on(db.store.insert_token(NewToken {
            id: new.id,
            label: args.label,
            scope: args.scope.name().to_string(),
            salt: new.salt,
            hash: new.hash,
        }))
        .context("storing the token")?;
    eprintln!(
        "token {} (scope {}) stored in {}; it is shown once, below:",
        stored.id,
        stored.scope,
        redacted(&args.db.db.to_string_lossy())
    );
    println!("{}", new.token);
    Ok(ExitCode::SUCCESS)
}

fn list(args: DbArgs) -> anyhow::Result<ExitCode> {
    let db = open(&args)?;
    let tokens = db
        .block_on(db.store.list_tokens())
        .context("listing tokens")?;
    let mut out = csv::Writer::from_writer(std::io::stdout().lock());
    out.write_record(["id", "scope", "label", "created_at", "revoked_at"])?;
    for token in tokens {
        out.write_record([
            token.id.as_str(),
            token.scope.as_str(),
            token.label.as_deref().unwrap_or(""),
            token.created_at.as_str(),
            token.revoked_at.as_deref().unwrap_or(""),
        ])?;
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

fn revoke(args: RevokeArgs) -> anyhow::Result<ExitCode> {
    let db = open(&args.db)?;
    let id = args
        .id
        .strip_prefix(auth::TOKEN_PREFIX)
        .and_then(|rest| rest.split('_').next())
        .unwrap_or(&args.id)
        .to_string();
    match db.block_on(db.store.revoke_token(id)) {
        Ok(token) => {
            eprintln!(
                "token {} revoked at {}",
                token.id,
                token.revoked_at.as_deref().unwrap_or("?")
            );
            Ok(ExitCode::SUCCESS)
        }
        Err(StoreError::NotFound { id, .. }) => anyhow::bail!(
            "ID: no token {id:?} in {}; `swayid token list --db {}` shows the ids",
            redacted(&args.db.db.to_string_lossy()),
            redacted(&args.db.db.to_string_lossy())
        ),
        Err(e) => Err(e).context("revoking the token"),
    }
}
