//! The schema of every backend as one ordered list of migrations: entry *k*
//! takes a database from schema version *k* to *k + 1*, written once for
//! SQLite and once for PostgreSQL, so the two backends cannot drift apart in
//! what they store. Each backend applies the pending entries at start in one
//! transaction under a lock (SQLite: `BEGIN IMMEDIATE`; PostgreSQL: a
//! transaction-scoped advisory lock), so several servers starting on one
//! database at once apply each migration exactly once. Append only: never
//! edit a released migration.

use super::Signals;
use serde_json::Value;
use swayid_core::recording::Samples;

/// One step of the schema.
pub struct Migration {
    /// What the step does, for the log.
    pub what: &'static str,
    pub sqlite: &'static str,
    pub postgres: &'static str,
    /// After the SQL, recordings whose signals are still JSON text inside
    /// `document` are rewritten with them as BLOBs ([`split_document`]).
    pub split_signals: bool,
    /// After the SQL, fits whose report holds its model FRF as JSON text
    /// are rewritten with it as float64 bytes in `frf_model`
    /// ([`super::fit_model::split_report`]).
    pub compact_fit_models: bool,
}

/// Every migration, oldest first; the schema version is how many have been
/// applied.
pub const MIGRATIONS: &[Migration] = &[
    Migration {
        what: "recordings and their fits",
        sqlite: "CREATE TABLE recordings (
            seq        INTEGER PRIMARY KEY AUTOINCREMENT,
            id         TEXT NOT NULL UNIQUE,
            created_at TEXT NOT NULL,
            label      TEXT,
            condition  TEXT,
            summary    TEXT NOT NULL,
            document   TEXT NOT NULL
        );
        CREATE INDEX recordings_label ON recordings(label, seq);
        CREATE INDEX recordings_condition ON recordings(condition, seq);
        CREATE TABLE fits (
            seq            INTEGER PRIMARY KEY AUTOINCREMENT,
            id             TEXT NOT NULL UNIQUE,
            recording_id   TEXT NOT NULL REFERENCES recordings(id) ON DELETE CASCADE,
            created_at     TEXT NOT NULL,
            model          TEXT NOT NULL,
            swayid_version TEXT NOT NULL,
            request        TEXT NOT NULL,
            report         TEXT NOT NULL
        );
        CREATE INDEX fits_recording ON fits(recording_id, seq);",
        postgres: "CREATE TABLE recordings (
            seq        BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
            id         TEXT NOT NULL UNIQUE,
            created_at TEXT NOT NULL,
            label      TEXT,
            condition  TEXT,
            summary    TEXT NOT NULL,
            document   TEXT NOT NULL
        );
        CREATE INDEX recordings_label ON recordings(label, seq);
        CREATE INDEX recordings_condition ON recordings(condition, seq);
        CREATE TABLE fits (
            seq            BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
            id             TEXT NOT NULL UNIQUE,
            recording_id   TEXT NOT NULL REFERENCES recordings(id) ON DELETE CASCADE,
            created_at     TEXT NOT NULL,
            model          TEXT NOT NULL,
            swayid_version TEXT NOT NULL,
            request        TEXT NOT NULL,
            report         TEXT NOT NULL
        );
        CREATE INDEX fits_recording ON fits(recording_id, seq);",
        split_signals: false,
        compact_fit_models: false,
    },
    // A member recording cannot be deleted while its group exists (the
    // group's FRF is computed from it): group_members' foreign key has no
    // ON DELETE action, so the database refuses the delete. SQLite cannot
    // relax fits.recording_id's NOT NULL in place, so there fits is rebuilt
    // (rows, ids and order kept).
    Migration {
        what: "groups of recordings; a fit belongs to a recording or to a group",
        sqlite: "CREATE TABLE groups (
            seq        INTEGER PRIMARY KEY AUTOINCREMENT,
            id         TEXT NOT NULL UNIQUE,
            created_at TEXT NOT NULL,
            label      TEXT NOT NULL,
            request    TEXT NOT NULL
        );
        CREATE TABLE group_members (
            group_id     TEXT NOT NULL REFERENCES groups(id) ON DELETE CASCADE,
            position     INTEGER NOT NULL,
            recording_id TEXT NOT NULL REFERENCES recordings(id),
            PRIMARY KEY (group_id, position),
            UNIQUE (group_id, recording_id)
        );
        CREATE INDEX group_members_recording ON group_members(recording_id);
        CREATE TABLE fits_v2 (
            seq            INTEGER PRIMARY KEY AUTOINCREMENT,
            id             TEXT NOT NULL UNIQUE,
            recording_id   TEXT REFERENCES recordings(id) ON DELETE CASCADE,
            group_id       TEXT REFERENCES groups(id) ON DELETE CASCADE,
            created_at     TEXT NOT NULL,
            model          TEXT NOT NULL,
            swayid_version TEXT NOT NULL,
            request        TEXT NOT NULL,
            report         TEXT NOT NULL,
            CHECK ((recording_id IS NULL) <> (group_id IS NULL))
        );
        INSERT INTO fits_v2 (seq, id, recording_id, created_at, model, swayid_version, request, report)
            SELECT seq, id, recording_id, created_at, model, swayid_version, request, report FROM fits;
        DROP TABLE fits;
        ALTER TABLE fits_v2 RENAME TO fits;
        CREATE INDEX fits_recording ON fits(recording_id, seq);
        CREATE INDEX fits_group ON fits(group_id, seq);",
        postgres: "CREATE TABLE groups (
            seq        BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
            id         TEXT NOT NULL UNIQUE,
            created_at TEXT NOT NULL,
            label      TEXT NOT NULL,
            request    TEXT NOT NULL
        );
        CREATE TABLE group_members (
            group_id     TEXT NOT NULL REFERENCES groups(id) ON DELETE CASCADE,
            position     INTEGER NOT NULL,
            recording_id TEXT NOT NULL REFERENCES recordings(id),
            PRIMARY KEY (group_id, position),
            UNIQUE (group_id, recording_id)
        );
        CREATE INDEX group_members_recording ON group_members(recording_id);
        ALTER TABLE fits
            ALTER COLUMN recording_id DROP NOT NULL,
            ADD COLUMN group_id TEXT REFERENCES groups(id) ON DELETE CASCADE,
            ADD CONSTRAINT fits_one_target CHECK ((recording_id IS NULL) <> (group_id IS NULL));
        CREATE INDEX fits_group ON fits(group_id, seq);",
        split_signals: false,
        compact_fit_models: false,
    },
    // Access tokens (only a salted hash of each secret), and which token
    // stored each recording, group and fit, for audit. No foreign key to
    // tokens: tokens are revoked, never deleted.
    Migration {
        what: "access tokens; which token stored each recording, group and fit",
        sqlite: "CREATE TABLE tokens (
            seq        INTEGER PRIMARY KEY AUTOINCREMENT,
            id         TEXT NOT NULL UNIQUE,
            created_at TEXT NOT NULL,
            label      TEXT,
            scope      TEXT NOT NULL CHECK (scope IN ('read', 'write', 'admin')),
            salt       TEXT NOT NULL,
            hash       TEXT NOT NULL,
            revoked_at TEXT
        );
        ALTER TABLE recordings ADD COLUMN created_by_token TEXT;
        ALTER TABLE groups ADD COLUMN created_by_token TEXT;
        ALTER TABLE fits ADD COLUMN created_by_token TEXT;",
        postgres: "CREATE TABLE tokens (
            seq        BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
            id         TEXT NOT NULL UNIQUE,
            created_at TEXT NOT NULL,
            label      TEXT,
            scope      TEXT NOT NULL CHECK (scope IN ('read', 'write', 'admin')),
            salt       TEXT NOT NULL,
            hash       TEXT NOT NULL,
            revoked_at TEXT
        );
        ALTER TABLE recordings ADD COLUMN created_by_token TEXT;
        ALTER TABLE groups ADD COLUMN created_by_token TEXT;
        ALTER TABLE fits ADD COLUMN created_by_token TEXT;",
        split_signals: false,
        compact_fit_models: false,
    },
    // FRF points given directly, stored like recordings; a fit may belong
    // to one instead. SQLite rebuilds fits for its CHECK (rows, ids and
    // order kept); PostgreSQL replaces the constraint.
    Migration {
        what: "FRF points given directly; a fit of FRF points",
        sqlite: "CREATE TABLE frfs (
            seq        INTEGER PRIMARY KEY AUTOINCREMENT,
            id         TEXT NOT NULL UNIQUE,
            created_at TEXT NOT NULL,
            label      TEXT,
            summary    TEXT NOT NULL,
            document   TEXT NOT NULL
        );
        CREATE TABLE fits_v4 (
            seq              INTEGER PRIMARY KEY AUTOINCREMENT,
            id               TEXT NOT NULL UNIQUE,
            recording_id     TEXT REFERENCES recordings(id) ON DELETE CASCADE,
            group_id         TEXT REFERENCES groups(id) ON DELETE CASCADE,
            frf_id           TEXT REFERENCES frfs(id) ON DELETE CASCADE,
            created_at       TEXT NOT NULL,
            model            TEXT NOT NULL,
            swayid_version   TEXT NOT NULL,
            request          TEXT NOT NULL,
            report           TEXT NOT NULL,
            created_by_token TEXT,
            CHECK ((recording_id IS NOT NULL) + (group_id IS NOT NULL) + (frf_id IS NOT NULL) = 1)
        );
        INSERT INTO fits_v4 (seq, id, recording_id, group_id, created_at, model, swayid_version, request, report, created_by_token)
            SELECT seq, id, recording_id, group_id, created_at, model, swayid_version, request, report, created_by_token FROM fits;
        DROP TABLE fits;
        ALTER TABLE fits_v4 RENAME TO fits;
        CREATE INDEX fits_recording ON fits(recording_id, seq);
        CREATE INDEX fits_group ON fits(group_id, seq);
        CREATE INDEX fits_frf ON fits(frf_id, seq);",
        postgres: "CREATE TABLE frfs (
            seq        BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
            id         TEXT NOT NULL UNIQUE,
            created_at TEXT NOT NULL,
            label      TEXT,
            summary    TEXT NOT NULL,
            document   TEXT NOT NULL
        );
        ALTER TABLE fits
            ADD COLUMN frf_id TEXT REFERENCES frfs(id) ON DELETE CASCADE,
            DROP CONSTRAINT fits_one_target,
            ADD CONSTRAINT fits_one_target CHECK (
                (recording_id IS NOT NULL)::INT + (group_id IS NOT NULL)::INT
                    + (frf_id IS NOT NULL)::INT = 1
            );
        CREATE INDEX fits_frf ON fits(frf_id, seq);",
        split_signals: false,
        compact_fit_models: false,
    },
    // A recording's signals as float64 BLOBs beside its document; existing
    // rows are split by `split_document`.
    Migration {
        what: "recording signals as little-endian float64 BLOBs",
        sqlite: "ALTER TABLE recordings ADD COLUMN stimulus BLOB;
        ALTER TABLE recordings ADD COLUMN response BLOB NOT NULL DEFAULT x'';",
        postgres: "ALTER TABLE recordings
            ADD COLUMN stimulus BYTEA,
            ADD COLUMN response BYTEA NOT NULL DEFAULT ''::bytea;",
        split_signals: true,
        compact_fit_models: false,
    },
    // Joint fits over several members (recordings or groups), one condition
    // each. Members keep plain foreign keys; deleting a member recording or
    // group first deletes the joint fits it is in (in delete_recording and
    // delete_group), whose members then go by cascade.
    Migration {
        what: "joint fits over several conditions",
        sqlite: "CREATE TABLE joint_fits (
            seq            INTEGER PRIMARY KEY AUTOINCREMENT,
            id             TEXT NOT NULL UNIQUE,
            created_at     TEXT NOT NULL,
            model          TEXT NOT NULL,
            swayid_version TEXT NOT NULL,
            request        TEXT NOT NULL,
            report         TEXT NOT NULL
        );
        CREATE TABLE joint_fit_members (
            joint_fit_id TEXT NOT NULL REFERENCES joint_fits(id) ON DELETE CASCADE,
            position     INTEGER NOT NULL,
            condition    TEXT NOT NULL,
            recording_id TEXT REFERENCES recordings(id),
            group_id     TEXT REFERENCES groups(id),
            PRIMARY KEY (joint_fit_id, position),
            CHECK ((recording_id IS NULL) <> (group_id IS NULL))
        );
        CREATE INDEX joint_fit_members_recording ON joint_fit_members(recording_id);
        CREATE INDEX joint_fit_members_group ON joint_fit_members(group_id);",
        postgres: "CREATE TABLE joint_fits (
            seq            BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
            id             TEXT NOT NULL UNIQUE,
            created_at     TEXT NOT NULL,
            model          TEXT NOT NULL,
            swayid_version TEXT NOT NULL,
            request        TEXT NOT NULL,
            report         TEXT NOT NULL
        );
        CREATE TABLE joint_fit_members (
            joint_fit_id TEXT NOT NULL REFERENCES joint_fits(id) ON DELETE CASCADE,
            position     INTEGER NOT NULL,
            condition    TEXT NOT NULL,
            recording_id TEXT REFERENCES recordings(id),
            group_id     TEXT REFERENCES groups(id),
            PRIMARY KEY (joint_fit_id, position),
            CHECK ((recording_id IS NULL) <> (group_id IS NULL))
        );
        CREATE INDEX joint_fit_members_recording ON joint_fit_members(recording_id);
        CREATE INDEX joint_fit_members_group ON joint_fit_members(group_id);",
        split_signals: false,
        compact_fit_models: false,
    },
    // A fit's model FRF (a point per measured frequency: 5 000 at 1 kHz,
    // about 75 bytes each as JSON text, a fifth of the recording's signals)
    // as float64 bytes beside the rest of its report; existing rows are
    // rewritten by `fit_model::split_report`, and read back byte for byte.
    Migration {
        what: "a fit's model FRF as little-endian float64 bytes",
        sqlite: "ALTER TABLE fits ADD COLUMN frf_model BLOB;",
        postgres: "ALTER TABLE fits ADD COLUMN frf_model BYTEA;",
        split_signals: false,
        compact_fit_models: true,
    },
];

/// The schema version a fully migrated database has.
pub fn latest_version() -> i64 {
    MIGRATIONS.len() as i64
}

/// A recording document stored as JSON text, split into the document without
/// its signal arrays and the arrays: the top-level `stimulus` and
/// `response`, when they are arrays of numbers, move to [`Signals`]; anything
/// else stays in the document as it was. `None` when the text is not a JSON
/// object (left as it is; reading it reports it as corrupt, as before).
pub fn split_document(document: &str) -> Option<(String, Signals)> {
    let Ok(Value::Object(mut object)) = serde_json::from_str::<Value>(document) else {
        return None;
    };
    let mut take = |name: &str| -> Option<Vec<f64>> {
        let numbers = match object.get(name) {
            Some(Value::Array(items)) => items.iter().map(Value::as_f64).collect(),
            _ => None,
        };
        if numbers.is_some() {
            object.remove(name);
        }
        numbers
    };
    let stimulus = take("stimulus");
    let response = take("response").unwrap_or_default();
    let rest = serde_json::to_string(&Value::Object(object)).ok()?;
    Some((
        rest,
        Signals {
            stimulus: stimulus.map(Samples::from),
            response: response.into(),
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_document_loses_its_number_arrays_and_keeps_the_rest() {
        let (rest, signals) = split_document(
            r#"{"sample_rate_hz":100.0,"stimulus":[0.1,-2e-3,5],"response":[1.5e300],"unit":"deg"}"#,
        )
        .unwrap();
        assert_eq!(rest, r#"{"sample_rate_hz":100.0,"unit":"deg"}"#);
        assert_eq!(signals.stimulus.as_deref(), Some(&[0.1, -0.002, 5.0][..]));
        assert_eq!(signals.response, vec![1.5e300]);
        let (rest, signals) = split_document(r#"{"response":["a"],"x":1}"#).unwrap();
        assert_eq!(rest, r#"{"response":["a"],"x":1}"#);
        assert_eq!(signals, Signals::default());
        assert!(split_document("[1,2]").is_none());
    }
}
