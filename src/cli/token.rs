//! `swayid token create|list|revoke`: the access tokens of a database, for
//! `swayid serve --auth tokens`. Tokens are managed here only, never over
//! HTTP. `create` prints the new token once (stdout, alone on its line);
//! only its id, scope, label and a salted hash are stored.

use anyhow::Context;
use clap::{Args, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use swayid::auth::{self, Scope, MAX_TOKEN_LABEL_CHARS};
use swayid::store::{NewToken, SqliteStore, Store, StoreError};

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
    /// The database `swayid serve --db` uses (created if missing).
    #[arg(long, default_value = "./swayid.db")]
    pub db: PathBuf,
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

fn open(db: &DbArgs) -> anyhow::Result<SqliteStore> {
    SqliteStore::open(&db.db).with_context(|| format!("opening database {}", db.db.display()))
}

/// Runs one store call to completion (the store is async; the CLI is not).
fn block_on<T>(future: swayid::store::StoreFuture<'_, T>) -> Result<T, StoreError> {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| StoreError::Worker(e.to_string()))?
        .block_on(future)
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
    let store = open(&args.db)?;
    let new = auth::new_token()?;
    let stored = block_on(store.insert_token(NewToken {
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
        args.db.db.display()
    );
    println!("{}", new.token);
    Ok(ExitCode::SUCCESS)
}

fn list(args: DbArgs) -> anyhow::Result<ExitCode> {
    let store = open(&args)?;
    let tokens = block_on(store.list_tokens()).context("listing tokens")?;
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
    let store = open(&args.db)?;
    let id = args
        .id
        .strip_prefix(auth::TOKEN_PREFIX)
        .and_then(|rest| rest.split('_').next())
        .unwrap_or(&args.id)
        .to_string();
    match block_on(store.revoke_token(id)) {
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
            args.db.db.display(),
            args.db.db.display()
        ),
        Err(e) => Err(e).context("revoking the token"),
    }
}
