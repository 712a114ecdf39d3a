openapi: 3.1.0
info:
  title: swayid
  version: 0.1.0
  summary: Identify human balance control from support-surface tilt experiments.
  description: |
    Post a recording of platform tilt (stimulus) and body sway (response);
    get the frequency response function (FRF) with coherence and the fit of
    Peterka's independent-channel model with standard errors and VAF.

    Units: every quantity carries its unit in its field name (`_hz`, `_s`,
    `_kg`, `_m`, `_kgm2`, `_deg`, `_pct`) or in its schema description.
    Angles in recordings and signals are in the document's `unit` (`deg` or
    `rad`, default `deg`); internally swayid works in SI with angles in
    radians. FRFs of sway angle over tilt angle are unitless.

    Errors are `application/problem+json` (RFC 9457) with the offending
    `field` where one input is to blame: 400 a body that cannot be parsed at
    all (JSON or CSV syntax, cut off) or a query string or path that is not
    valid, 404 unknown id or path, 405 method not served, 413 body over the
    limit (64 MiB by default), 415 unsupported content type, 422 a body that
    parses but has wrong types, unknown or missing fields, values out of
    range, or is a JSON array where an object is expected (the same for
    recording, fit, group and simulation bodies), 500 server fault. A
    misspelt subject key is 422 on `subject`, listing the two key sets a
    subject may have. A failed request stores nothing.

    Limits (each a `swayid serve` flag): 408 when a request body does not
    arrive within `--body-timeout-s`; 414 for a path and query over 8 KiB;
    431 for headers over 32 KiB in all; 503 with `Retry-After` when the
    heavy-work queue is full (`--max-queued-jobs`), when no body buffer is
    free in time (`--max-buffered-bodies`) or when the store cannot take the
    write now; 504 when a request's heavy work (parsing, FRF, fit,
    simulation, plot) runs past `--job-timeout-s` and is cancelled; 507 when
    the store is out of space. A 500 says only "internal error" with the
    `request_id` (the detail is in the server's log). Nothing is acknowledged
    that was not durably stored. `x-request-id` is echoed, cut to 128
    characters of `A–Z a–z 0–9 - _ . :`.

    Access (`swayid serve` flags): with `--auth tokens` every `/v1`
    request and `/metrics` need a bearer token (see the `bearerToken`
    security scheme): 401 without a valid one, 403 when its scope is too
    small; `/healthz`, `/readyz` and `/openapi.yaml` stay open. What a
    token stores carries `created_by_token`, the token's id. Every request
    but the probes must name an allowed host in its Host header
    (`--allowed-host`), else 421: the defence against DNS rebinding. CORS
    is off unless `--cors-origin` names origins.
  license:
    name: MIT OR Apache-2.0
    identifier: MIT OR Apache-2.0
servers:
  - url: http://127.0.0.1:8080
    description: "`swayid serve` with its default --addr"

# Tokens are needed only with `swayid serve --auth tokens`; `{}` is the
# default server without them.
security:
  - bearerToken: []
  - {}

paths:
  /healthz:
    get:
      summary: Liveness check
      operationId: healthz
      security: []
      responses:
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "200":
          description: The server is up.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Health" }

  /readyz:
    get:
      summary: Readiness check
      description: "200 while the heavy-work queue takes jobs and the store takes writes; 503 naming what is not ready. `/healthz` is the liveness check."
      operationId: readyz
      security: []
      responses:
        "200":
          description: Ready.
          content:
            application/json:
              schema:
                type: object
                required: [status]
                properties:
                  status: { const: ready }
        "503": { $ref: "#/components/responses/Unavailable" }

  /openapi.yaml:
    get:
      summary: This document
      operationId: openapi
      security: []
      responses:
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "200":
          description: The OpenAPI 3.1 description of the served API.
          content:
            application/yaml:
              schema: { type: object, description: "This document (YAML; an object once parsed)." }

  /metrics:
    get:
      summary: The service's metrics (Prometheus text format)
      description: |
        Requests by route template (never the raw URI) and status
        (`swayid_http_requests_total`), request latency histograms
        (`swayid_http_request_duration_seconds`), the heavy-work queue
        (`swayid_heavy_jobs_running`, `swayid_heavy_jobs_waiting`,
        `swayid_heavy_jobs_refused_total`), FRF and fit durations
        (`swayid_frf_duration_seconds{of}`, `swayid_fit_duration_seconds{target}`),
        store errors by operation and kind (`swayid_store_errors_total`) and
        the database's size in bytes (`swayid_database_size_bytes`). With
        `--auth tokens` it needs a read token, unless scraped on
        `--metrics-addr` (a loopback address of its own, without tokens).
      operationId: metrics
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "200":
          description: The metrics now.
          content:
            text/plain:
              schema: { type: string, description: "Prometheus text exposition format 0.0.4 (`text/plain; version=0.0.4`)." }

  /v1/prts:
    get:
      summary: Generate a PRTS perturbation signal
      description: |
        A pseudorandom ternary sequence (PRTS) tilt signal: velocity held
        constant within each state, position its integral (starting at exactly
        0 and returning to 0 every period). Give `preset`, or `order` with
        `state_duration_s`. JSON by default; `Accept: text/csv` gives the CSV
        table `time,velocity,position` (s, unit/s, unit). At most 2 000 000
        samples per request.
      operationId: getPrts
      parameters:
        - { name: preset, in: query, schema: { type: string, enum: [prts-80, prts-242] },
            description: "Published signal: prts-80 (order 4, 0.25 s states, 20 s period) or prts-242 (order 5, 0.25 s states, 60.5 s period)." }
        - { name: order, in: query, schema: { type: integer, minimum: 2, maximum: 7 },
            description: "Shift-register stages n; the sequence has 3^n − 1 states. Not with preset." }
        - { name: state_duration_s, in: query, schema: { type: number, exclusiveMinimum: 0 },
            description: "Duration of each ternary state, in s (required with order; overrides a preset's)." }
        - { name: feedback, in: query, schema: { type: string, pattern: "^-?[0-9]+(,-?[0-9]+)*$" },
            description: "Feedback coefficients, one per stage, each −1, 0 or 1, comma separated. Default: the built-in primitive feedback." }
        - { name: seed, in: query, schema: { type: string, pattern: "^-?[0-9]+(,-?[0-9]+)*$" },
            description: "Initial register contents, one per stage, comma separated. Default 0,…,0,1." }
        - { name: start_state, in: query, schema: { type: integer, minimum: 0, default: 0 },
            description: "Start the sequence at this state (0-based circular shift)." }
        - { name: invert, in: query, schema: { type: boolean, default: false },
            description: "Invert the sign of the signal." }
        - { name: sample_rate_hz, in: query, required: true, schema: { type: number, minimum: 0.001, maximum: 1000000 },
            description: "Sample rate, in Hz (0.001 to 10⁶); state_duration_s × sample_rate_hz must be a whole number." }
        - { name: amplitude_pp, in: query, required: true, schema: { type: number, exclusiveMinimum: 0, maximum: 1000000 },
            description: "Peak-to-peak amplitude of the position signal, in `unit` (at most 10⁶ deg, 17453.29 rad)." }
        - { name: unit, in: query, schema: { $ref: "#/components/schemas/AngleUnit" },
            description: "Angle unit of the amplitude and of the output (velocity in unit/s)." }
        - { name: cycles, in: query, schema: { type: integer, minimum: 1, default: 1 },
            description: "Number of complete periods; cycles × samples per period + lead-in + lead-out is at most 2000000 samples (422 otherwise, before anything is generated)." }
        - { name: lead_in_s, in: query, schema: { type: number, minimum: 0, default: 0 },
            description: "Zeros before the first period, in s." }
        - { name: lead_out_s, in: query, schema: { type: number, minimum: 0, default: 0 },
            description: "Zeros after the last period, in s." }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: The signal.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/SignalDocument" }
            text/csv:
              schema: { type: string, description: "Header `time,velocity,position`; time in s, velocity in unit/s, position in unit; shortest round-trip decimals." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/stimuli/multisine:
    get:
      summary: Design a multisine
      description: |
        A periodic multisine x(t) = Σ a_i cos(2π k_i t / period_s + φ_i): power
        on the chosen harmonics k_i of 1/period_s only (exactly zero, up to
        rounding, on every other DFT line of a period), amplitudes flat or
        ∝ f^−k, phases by Schroeder's formula or optimised for a low crest
        factor (iterative clipping, then L_p-norm minimisation after Guillaume
        et al. 1991; deterministic). The position spans amplitude_pp peak to
        peak over a period. JSON by default; `Accept: text/csv` gives the CSV
        table. At most 2 000 000 samples, 100 000 lines, and 262 144 samples
        in a period whose phases are optimised (422 before anything is made).
      operationId: getMultisine
      parameters:
        - { name: period_s, in: query, required: true, schema: { type: number, exclusiveMinimum: 0 },
            description: "Period, in s; period_s × sample_rate_hz must be a whole number (at least 4)." }
        - { name: lines, in: query, schema: { type: string, default: odd },
            description: "Excited lines: all, odd, odd-odd (harmonics 1, 5, 9, …), random-odd (one of every three consecutive odd harmonics left out at random, from seed), or comma-separated harmonic numbers (1 = 1/period_s), strictly increasing, below Nyquist." }
        - { name: f_max_hz, in: query, schema: { type: number, exclusiveMinimum: 0 },
            description: "Highest excited frequency, in Hz, below Nyquist (required unless lines is a list)." }
        - { name: f_min_hz, in: query, schema: { type: number, minimum: 0, default: 0 },
            description: "Lowest excited frequency, in Hz." }
        - { name: amplitude_exponent, in: query, schema: { type: number, minimum: -4, maximum: 4, default: 0 },
            description: "Line amplitudes ∝ f^−k: 0 flat, 1 for 1/f." }
        - { name: phases, in: query, schema: { type: string, enum: [schroeder, optimised, optimized], default: schroeder },
            description: "Phase rule: Schroeder's closed form, or crest-factor optimised from it." }
        - { name: seed, in: query, schema: { type: integer, minimum: 0, default: 0 },
            description: "Seed of the random-odd grid." }
        - { name: amplitude_pp, in: query, schema: { type: number, exclusiveMinimum: 0, maximum: 1000000, default: 1 },
            description: "Peak-to-peak position over a period, in unit." }
        - { name: cycles, in: query, schema: { type: integer, minimum: 1, default: 1 },
            description: "Number of complete periods." }
        - { name: sample_rate_hz, in: query, required: true, schema: { type: number, minimum: 0.001, maximum: 1000000 },
            description: "Sample rate, in Hz (0.001 to 10⁶)." }
        - { name: unit, in: query, schema: { $ref: "#/components/schemas/AngleUnit" },
            description: "Angle unit of the amplitudes, limits and output (velocity in unit/s, acceleration in unit/s²)." }
        - { name: max_velocity, in: query, schema: { type: number, exclusiveMinimum: 0 },
            description: "The platform's largest |velocity|, in unit/s: a design whose peak velocity exceeds it is 422 naming max_velocity, its value and the limit." }
        - { name: max_acceleration, in: query, schema: { type: number, exclusiveMinimum: 0 },
            description: "The platform's largest |acceleration|, in unit/s²: a design whose peak acceleration exceeds it is 422 naming max_acceleration." }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: The stimulus.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/StimulusDocument" }
            text/csv:
              schema: { type: string, description: "Header `time,velocity,position` (as GET /v1/prts); time in s, velocity in unit/s, position in unit; shortest round-trip decimals." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/stimuli/sum-of-sines:
    get:
      summary: Design a sum of sines
      description: |
        x(t) = Σ a_i sin(2π f_i t + φ_i) for duration_s, evaluated in closed
        form at every sample with its exact velocity and acceleration. At most
        1000 frequencies and 10⁸ frequencies × samples.
      operationId: getSumOfSines
      parameters:
        - { name: frequencies_hz, in: query, required: true, schema: { type: string },
            description: "Frequencies f_i, in Hz, comma separated or an inclusive range start:stop:step; each above 0 and below Nyquist." }
        - { name: amplitudes, in: query, required: true, schema: { type: string },
            description: "Zero-to-peak amplitudes a_i, in unit, comma separated, one per frequency, each above 0." }
        - { name: phases_deg, in: query, schema: { type: string },
            description: "Phases φ_i, in degrees, comma separated, one per frequency (default all 0)." }
        - { name: duration_s, in: query, required: true, schema: { type: number, exclusiveMinimum: 0 },
            description: "Length, in s (a whole number of samples)." }
        - { name: sample_rate_hz, in: query, required: true, schema: { type: number, minimum: 0.001, maximum: 1000000 },
            description: "Sample rate, in Hz (0.001 to 10⁶)." }
        - { name: unit, in: query, schema: { $ref: "#/components/schemas/AngleUnit" },
            description: "Angle unit of the amplitudes, limits and output (velocity in unit/s, acceleration in unit/s²)." }
        - { name: max_velocity, in: query, schema: { type: number, exclusiveMinimum: 0 },
            description: "The platform's largest |velocity|, in unit/s: a design whose peak velocity exceeds it is 422 naming max_velocity, its value and the limit." }
        - { name: max_acceleration, in: query, schema: { type: number, exclusiveMinimum: 0 },
            description: "The platform's largest |acceleration|, in unit/s²: a design whose peak acceleration exceeds it is 422 naming max_acceleration." }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: The stimulus.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/StimulusDocument" }
            text/csv:
              schema: { type: string, description: "Header `time,velocity,position` (as GET /v1/prts); time in s, velocity in unit/s, position in unit; shortest round-trip decimals." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/stimuli/stepped-sine:
    get:
      summary: Design a stepped sine
      description: |
        One sine of amplitude_pp / 2 held for `periods` whole periods at each
        frequency in turn (the postural-coordination protocol: 0.1:0.65:0.05,
        10 periods), every step starting at phase 0, with optional linear
        frequency ramps of ramp_periods cycles between steps (phase
        continuous). The document lists each step's start and duration. At
        most 1000 steps and 2 000 000 samples.
      operationId: getSteppedSine
      parameters:
        - { name: frequencies_hz, in: query, required: true, schema: { type: string },
            description: "Step frequencies in playing order, in Hz: an inclusive range start:stop:step (values rounded to 10⁻¹² Hz, so 0.1:0.65:0.05 ends at 0.65) or comma separated; each above 0 and below Nyquist." }
        - { name: periods, in: query, schema: { type: integer, minimum: 1, default: 10 },
            description: "Whole periods held at each step." }
        - { name: ramp_periods, in: query, schema: { type: number, minimum: 0, default: 0 },
            description: "Cycles of the linear frequency ramp between consecutive steps (it lasts 2·ramp_periods / (f_i + f_i+1) s)." }
        - { name: amplitude_pp, in: query, schema: { type: number, exclusiveMinimum: 0, maximum: 1000000, default: 1 },
            description: "Peak-to-peak position, in unit." }
        - { name: sample_rate_hz, in: query, required: true, schema: { type: number, minimum: 0.001, maximum: 1000000 },
            description: "Sample rate, in Hz (0.001 to 10⁶)." }
        - { name: unit, in: query, schema: { $ref: "#/components/schemas/AngleUnit" },
            description: "Angle unit of the amplitudes, limits and output (velocity in unit/s, acceleration in unit/s²)." }
        - { name: max_velocity, in: query, schema: { type: number, exclusiveMinimum: 0 },
            description: "The platform's largest |velocity|, in unit/s: a design whose peak velocity exceeds it is 422 naming max_velocity, its value and the limit." }
        - { name: max_acceleration, in: query, schema: { type: number, exclusiveMinimum: 0 },
            description: "The platform's largest |acceleration|, in unit/s²: a design whose peak acceleration exceeds it is 422 naming max_acceleration." }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: The stimulus.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/StimulusDocument" }
            text/csv:
              schema: { type: string, description: "Header `time,velocity,position` (as GET /v1/prts); time in s, velocity in unit/s, position in unit; shortest round-trip decimals." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/recordings:
    post:
      summary: Store a recording
      description: |
        The recording is parsed, validated and checked (cycles, odd-harmonic
        check, power: every check of the FRF with default options) before
        anything is stored; a refused recording stores nothing. The rest of
        that FRF (its points, cycle averages and warnings, which cannot refuse
        the recording) is made while the recording is written, and the answer
        comes after the commit. The stored document is the canonical JSON
        recording, every number exactly as posted: the `stimulus` and
        `response` arrays are kept as float64 values (not as text) and read
        back with the shortest text that gives the same bits, so the posted
        text itself is not kept (`1.50` reads back as `1.5`). With `Content-Type:
        text/csv` the body is a CSV table (header row; `time` (s, optional),
        `stimulus`, `response`, or named by the `*_column` parameters; comma,
        semicolon or tab separated), and likewise for MAT, C3D, NumPy `.npy`
        (`application/x-npy`) and raw float64 rows
        (`application/octet-stream` with `format=f64le`), the recording's
        options are the query parameters below (not accepted with JSON bodies, which carry them in
        the document: a JSON post with query parameters is 400 on `query`).
      operationId: postRecording
      parameters:
        - { name: sample_rate_hz, in: query, schema: { type: number, exclusiveMinimum: 0 }, description: "Input option: sample rate, in Hz (default: derived from a uniform time column; with a time column the two must agree within 0.1 %)." }
        - { name: unit, in: query, schema: { $ref: "#/components/schemas/AngleUnit" }, description: "Input option: angle unit of the stimulus and response columns (default: the units row's, else deg)." }
        - { name: stimulus_kind, in: query, schema: { type: string, enum: [angle, torque], default: angle }, description: "Input option: the stimulus column holds an angle (in unit) or a joint torque in N·m (never converted; magnitudes up to 10⁵ N·m; fitted with model impedance, FRF in rad/(N·m))." }
        - { name: time_column, in: query, schema: { type: string, default: time }, description: "Input option: the time column, by header name or 1-based position (an all-digit value)." }
        - { name: stimulus_column, in: query, schema: { type: string, default: stimulus }, description: "Input option: the support-surface angle column, by name or 1-based position. A name that is not there is 422 listing the columns found." }
        - { name: visual_stimulus_column, in: query, schema: { type: string }, description: "Input option: a second stimulus' column, the visual-scene angle (CSV, MAT and array files), by name or 1-based position; with stimulus_visual_design." }
        - { name: stimulus_design, in: query, schema: { type: string }, description: "Input option: the stimulus design as JSON text (a StimulusDesign), instead of preset." }
        - { name: stimulus_visual_design, in: query, schema: { type: string }, description: "Input option: the visual stimulus' design as JSON text (a StimulusDesign)." }
        - { name: response_column, in: query, schema: { type: string, default: response }, description: "Input option: the body-sway angle column, by name or 1-based position." }
        - { name: hip_height_m, in: query, schema: { type: number, exclusiveMinimum: 0 }, description: "Input option: compute the response from hip and shoulder marker columns (AP displacement, in marker_unit) instead of reading it (Winter's segment table; body height from marker_body_height_m, else height_m); height of the hip marker above the ankle axis, in m (with shoulder_height_m)." }
        - { name: shoulder_height_m, in: query, schema: { type: number, exclusiveMinimum: 0 }, description: "Input option: height of the shoulder marker above the ankle axis, in m (with hip_height_m)." }
        - { name: marker_body_height_m, in: query, schema: { type: number, exclusiveMinimum: 0 }, description: "Input option: body height for the marker geometry, in m (default: height_m)." }
        - { name: hip_column, in: query, schema: { type: string, default: hip }, description: "Input option: the hip marker column, by name or 1-based position." }
        - { name: shoulder_column, in: query, schema: { type: string, default: shoulder }, description: "Input option: the shoulder marker column, by name or 1-based position." }
        - { name: sway_angle, in: query, schema: { type: string, enum: [com, leg, trunk], default: com }, description: "Input option: which angle the markers give as the response: whole-body CoM (without feet) about the ankle, or the leg or trunk segment." }
        - { name: skip_rows, in: query, schema: { type: integer, minimum: 0, default: 0 }, description: "Input option: lines before the header row to skip." }
        - { name: comment, in: query, schema: { type: string, minLength: 1, maxLength: 1 }, description: "Input option: lines starting with this ASCII character are comments (e.g. #)." }
        - { name: units_row, in: query, schema: { type: boolean, default: false }, description: "Input option: the line after the header holds each column's unit (s/ms, deg/rad, m/mm); used unless the unit options say otherwise." }
        - { name: time_unit, in: query, schema: { type: string, enum: [s, ms], default: s }, description: "Input option: unit of the time column. A median step of 1 or more read as seconds is refused as looking like milliseconds." }
        - { name: marker_unit, in: query, schema: { type: string, enum: [m, mm], default: m }, description: "Input option: unit of the marker columns." }
        - { name: decimal_comma, in: query, schema: { type: boolean }, description: "Input option: numbers use a decimal comma (default: only in semicolon-separated files)." }
        - { name: resample_hz, in: query, schema: { type: number, exclusiveMinimum: 0 }, description: "Input option: resample irregular time stamps onto a uniform grid at this rate, in Hz, by linear interpolation (at most 16 × the file's samples); the recording's `input.resampled` and the FRF record it with the largest original step. Without it, time steps more than 1 % off the sample interval are 422 on `time[k]`." }
        - { name: gaps, in: query, schema: { type: string, enum: [refuse, interpolate], default: refuse }, description: "Input option: blank or NaN cells are refused (422 naming the column and line), or runs of up to max_gap_samples are filled linearly (counted in `input.gaps_filled`)." }
        - { name: max_gap_samples, in: query, schema: { type: integer, minimum: 0, maximum: 10000, default: 10 }, description: "Input option: longest run of missing samples gaps=interpolate fills; longer runs are 422 with their position." }
        - { name: variable, in: query, schema: { type: string }, description: "Input option, MAT files: the variable holding the recording (422 listing the variables when it is not there, or when the file has several and none is named)." }
        - { name: platform_markers, in: query, schema: { type: string, pattern: "^[^,]+,[^,]+$" }, description: "Input option, C3D files: the stimulus as the platform angle from two platform marker labels A,B: atan(Δvertical / ΔAP), in unit." }
        - { name: ap_axis, in: query, schema: { type: string, enum: [x, y, z], default: x }, description: "Input option, C3D files: the anterior–posterior axis of the marker coordinates (the vertical is z, or y when the AP axis is z)." }
        - { name: columns, in: query, schema: { type: string, pattern: "^[^,]+(,[^,]+)*$" }, description: "Input option, raw and NumPy arrays (required there): the name of each column in order, comma-separated, at most 64 (e.g. stimulus,response or time,stimulus,response); the *_column parameters then choose among them by name or position. A count that differs from a .npy array's columns is 422 on `columns`." }
        - { name: format, in: query, schema: { type: string, enum: [f64le] }, description: "Input option, application/octet-stream bodies (required there; not with .npy): the binary layout, f64le = little-endian IEEE 754 float64, the values of one row (one per column) after another. A body that is not a whole number of rows is 400 on `file`." }
        - { name: align, in: query, schema: { type: string, enum: [none, auto], default: none }, description: "Input option: auto finds the first full PRTS cycle of the recorded stimulus by cross-correlating it with the ideal sequence (needs a preset and a recorded stimulus; not with start_sample or cycle_starts) and sets start_sample (never the stimulus lag); reported in `input.alignment`; 422 on `align` when the peak is not clear." }
        - { name: cycle_samples, in: query, schema: { type: integer, minimum: 4 }, description: "Input option: samples per stimulus cycle." }
        - { name: skip_cycles, in: query, schema: { type: integer, minimum: 0, default: 1 }, description: "Input option: leading cycles discarded as transient." }
        - { name: start_sample, in: query, schema: { type: integer, minimum: 0, default: 0 }, description: "Input option: first sample of the first cycle." }
        - { name: cycle_starts, in: query, schema: { type: string, pattern: "^[0-9]+(,[0-9]+)*$" }, description: "Input option: explicit cycle start samples, comma separated, strictly increasing (takes precedence)." }
        - { name: stimulus_lag_samples, in: query, schema: { type: integer, default: 0 }, description: "Input option: stimulus windows start this many samples after the response windows." }
        - { name: preset, in: query, schema: { type: string, enum: [prts-80, prts-242] }, description: "Input option: the named PRTS design used (gives the cycle length; with stimulus_amplitude_pp replaces a missing stimulus column). `prts` is accepted as an older spelling." }
        - { name: order, in: query, schema: { type: integer, minimum: 2, maximum: 7 }, description: "Input option: PRTS order, with state_duration_s (instead of preset)." }
        - { name: state_duration_s, in: query, schema: { type: number, exclusiveMinimum: 0 }, description: "Input option: PRTS state duration, in s." }
        - { name: stimulus_amplitude_pp, in: query, schema: { type: number, exclusiveMinimum: 0 }, description: "Input option: peak-to-peak amplitude of the ideal PRTS stimulus, in unit (when there is no stimulus column)." }
        - { name: mass_kg, in: query, schema: { type: number, minimum: 10, maximum: 300 }, description: "CSV: subject body mass, in kg (with height_m)." }
        - { name: height_m, in: query, schema: { type: number, minimum: 0.5, maximum: 2.5 }, description: "CSV: subject height, in m (with mass_kg)." }
        - { name: m_kg, in: query, schema: { type: number, minimum: 5, maximum: 300 }, description: "CSV: body mass above the ankles, in kg (with h_m, J_kgm2)." }
        - { name: h_m, in: query, schema: { type: number, minimum: 0.2, maximum: 1.5 }, description: "CSV: centre-of-mass height above the ankle, in m." }
        - { name: J_kgm2, in: query, schema: { type: number, minimum: 1, maximum: 500 }, description: "CSV: moment of inertia about the ankle, in kg·m²." }
        - { name: label, in: query, schema: { type: string, maxLength: 256 }, description: "CSV: free label (e.g. subject id), filterable." }
        - { name: condition, in: query, schema: { type: string, maxLength: 256 }, description: "CSV: condition label, filterable." }
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/Recording" }
            example:
              sample_rate_hz: 6
              unit: deg
              cycle_samples: 6
              skip_cycles: 1
              stimulus: [1, 1, 1, -1, -1, -1, 1, 1, 1, -1, -1, -1, 1, 1, 1, -1, -1, -1, 0.5]
              response: [0, 0, 0, 0, 0, 0, 1, 2, 3, 4, 5, 6, 3, 2, 1, 6, 5, 4, 9]
              subject: { mass_kg: 75, height_m: 1.8 }
              label: fixture
          text/csv:
            schema: { type: string }
          application/x-matlab-data:
            schema: { type: string, format: binary, description: "A MATLAB level-5 MAT file (v7, compressed or not; not v7.3/HDF5): the variable named by `variable` (or the only one) is a numeric matrix (samples × columns, chosen by 1-based position), a struct with a numeric `data` matrix, `columnlabels` (cell of strings or char matrix; padding ignored; columns chosen by label) and optional `info` with the subject's `mass` (kg) and `height` (m); or, with no `variable`, equally long numeric vectors, one column per variable name. Stored as the decoded signals." }
          application/x-c3d:
            schema: { type: string, format: binary, description: "A C3D file: stimulus_column/response_column name analog channels (ANALOG:LABELS; (raw − OFFSET) × SCALE × GEN_SCALE applied); platform_markers gives the stimulus from two markers; hip_height_m/shoulder_height_m with hip_column/shoulder_column (POINT:LABELS) the sway from markers (AP position minus its mean over the trial). The rate is the analog rate when both signals are analog, else the frame rate (analog channels averaged over each frame). Invalid points are gaps. Stored as the decoded signals." }
          application/x-npy:
            schema: { type: string, format: binary, description: "A NumPy .npy file (format 1.0, 2.0 or 3.0, as np.save writes it) holding one 2-D array of shape (samples, columns): float64 or float32 (float32 widened exactly), either byte order, C or Fortran order; header at most 10 000 bytes, its shape matching the bytes that follow exactly (400 on `file` otherwise). The columns are named by `columns`; time, markers, gaps and every other input option as for CSV. Stored as the decoded signals." }
          application/octet-stream:
            schema: { type: string, format: binary, description: "Raw samples with format=f64le: little-endian float64, rows interleaved (row 0's value of every column, then row 1's, …), the columns named by `columns`; the body's length must be a whole number of rows. Sample rate from sample_rate_hz or a time column; every other input option as for CSV. Stored as the decoded signals." }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "507": { $ref: "#/components/responses/InsufficientStorage" }
        "408": { $ref: "#/components/responses/RequestTimeout" }
        "201":
          description: Stored.
          headers:
            Location: { description: "/v1/recordings/{id}", schema: { type: string } }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/RecordingSummary" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Unprocessable" }
    get:
      summary: List recordings, newest first
      operationId: listRecordings
      parameters:
        - { name: label, in: query, schema: { type: string }, description: "Only recordings with exactly this label." }
        - { name: condition, in: query, schema: { type: string }, description: "Only recordings with exactly this condition." }
        - { name: limit, in: query, schema: { type: integer, minimum: 1, maximum: 1000, default: 50 }, description: "Page size." }
        - { name: offset, in: query, schema: { type: integer, minimum: 0, default: 0 }, description: "Matching recordings to skip." }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: One page.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/RecordingList" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/recordings/{id}:
    parameters:
      - { $ref: "#/components/parameters/RecordingId" }
    get:
      summary: One recording, exactly as stored
      operationId: getRecording
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: The summary and the canonical recording document.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/StoredRecording" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
    delete:
      summary: Delete a recording and its fits
      description: "Refused with 409 (nothing deleted) while a group has the recording as a member: a group's averaged FRF is computed from its members. Delete the groups named in the problem's detail first."
      operationId: deleteRecording
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "507": { $ref: "#/components/responses/InsufficientStorage" }
        "204": { description: Deleted. }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "409": { $ref: "#/components/responses/Conflict" }

  /v1/recordings/{id}/frf:
    parameters:
      - { $ref: "#/components/parameters/RecordingId" }
    get:
      summary: The FRF of a recording
      description: "H = Φ_SS,BS / Φ_SS,SS and coherence γ² on the excited odd harmonics (Pasma et al. 2018 eqs. 1–2), with Peterka's 95 % bands. JSON by default; with `Accept: text/csv` the long FRF table (any other Accept gets JSON)."
      operationId: getFrf
      parameters:
        - { name: binning, in: query, schema: { type: string, enum: [none, peterka, log], default: none }, description: "none: every odd harmonic; peterka: Peterka's overlapping frequency groups; log: about points_per_decade points per decade." }
        - { name: points_per_decade, in: query, schema: { type: number, minimum: 1, maximum: 1000, default: 10 }, description: "With binning=log." }
        - { name: f_max_hz, in: query, schema: { type: number, exclusiveMinimum: 0 }, description: "Highest frequency analysed, in Hz (default: all excited harmonics below Nyquist)." }
        - { name: detrend, in: query, schema: { type: string, enum: [none, mean, linear], default: mean }, description: "What is taken out of the response before its spectra: none; mean (no harmonic sees a constant: the FRF equals none's, the cycle average loses its offset); linear: one line over the whole analysed span, its slope from the means of the analysed cycles (the periodic part cancels), for a drifting sway (see the drift warning)." }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: The FRF.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Frf" }
            text/csv:
              schema: { type: string, description: "With `Accept: text/csv`: the long FRF table of `swayid frf --format csv`, one row per FRF point under the header `f_hz,re,im,gain,phase_deg,coherence,gain_ci95_lo,gain_ci95_hi,phase_ci95_lo_deg,phase_ci95_hi_deg,stimulus_psd,response_psd,harmonics_merged` (Hz, unitless H, gain linear, degrees, PSDs in unit²/Hz, harmonics merged into the point); an empty cell where the JSON has null; every number in the shortest form that reads back to the same 64-bit float." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/recordings/{id}/fits:
    parameters:
      - { $ref: "#/components/parameters/RecordingId" }
    post:
      summary: Fit a model to the recording's FRF and store the fit
      description: "Answers with the stored fit (JSON), or with `Accept: text/csv` its parameter table; the Location header names the fit either way."
      operationId: postFit
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/FitRequest" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "507": { $ref: "#/components/responses/InsufficientStorage" }
        "408": { $ref: "#/components/responses/RequestTimeout" }
        "201":
          description: Fitted and stored.
          headers:
            Location: { description: "/v1/fits/{id}", schema: { type: string } }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/StoredFit" }
            text/csv:
              schema: { type: string, description: "With `Accept: text/csv`: the tidy parameter table of `swayid fit --format csv`, one row per parameter under the header `id,value,unit,sem,sem_residual,rel_sem,at_bound,fixed` (value and both SEMs in the parameter's unit, `1` for unitless; rel_sem the eq. 7 SEM over |value|; at_bound and fixed true or false); an empty cell where the JSON has null; shortest round-trip decimals." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Unprocessable" }
    get:
      summary: The fits of a recording, oldest first
      operationId: listFits
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: The fits.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/FitList" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }

  /v1/groups:
    post:
      summary: Define a group of recordings and get its averaged FRF
      description: |
        The seed paper's group analysis: the members' FRFs (computed with the
        group's binning and f_max_hz) averaged per frequency: the complex mean
        of H, the mean coherence, and the spread across subjects (sample SDs of
        gain, of phase about the mean phase, and of coherence). The members
        must share their frequency grid (cycle length, sample rate, frequency
        limit, binning); a mismatch is 422 with field `recording_ids` naming
        the recordings. An unknown recording id, or one given twice, is 422
        naming `recording_ids[k]` (404 is kept for the resource in the URL).
        The group stores its definition (this request); its FRF is computed
        from the members whenever it is read, and the members cannot be
        deleted while the group exists.
      operationId: postGroup
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/GroupRequest" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "507": { $ref: "#/components/responses/InsufficientStorage" }
        "408": { $ref: "#/components/responses/RequestTimeout" }
        "201":
          description: Stored.
          headers:
            Location: { description: "/v1/groups/{id}", schema: { type: string } }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Group" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/groups/{id}:
    parameters:
      - { $ref: "#/components/parameters/GroupId" }
    get:
      summary: One group with its averaged FRF
      description: "JSON by default; with `Accept: text/csv` the averaged FRF's long table with the members' spread."
      operationId: getGroup
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: The group.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Group" }
            text/csv:
              schema: { type: string, description: "With `Accept: text/csv`: the averaged FRF as the long table of GET /v1/recordings/{id}/frf (the mean's columns; the bands are empty, see the spread) followed by the members' spread `gain_sd,phase_sd_deg,coherence_sd` (empty for a group of one)." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
    delete:
      summary: Delete a group and its fits (its recordings stay)
      operationId: deleteGroup
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "507": { $ref: "#/components/responses/InsufficientStorage" }
        "204": { description: Deleted. }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }

  /v1/groups/{id}/fits:
    parameters:
      - { $ref: "#/components/parameters/GroupId" }
    post:
      summary: Fit a model to the group's averaged FRF and store the fit
      description: "The fit of POST /v1/recordings/{id}/fits on the averaged FRF, with the VAF against the mean of the members' cycle-averaged series. The pendulum is `subject` when given, else the mean of the members' m, h and J (each member then needs a subject: 422 on `subject` naming the one without). The FRF options are the group's: binning, points_per_decade and f_max_hz are refused here (422). With `Accept: text/csv` the answer is the fit's parameter table."
      operationId: postGroupFit
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/GroupFitRequest" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "507": { $ref: "#/components/responses/InsufficientStorage" }
        "408": { $ref: "#/components/responses/RequestTimeout" }
        "201":
          description: Fitted and stored.
          headers:
            Location: { description: "/v1/fits/{id}", schema: { type: string } }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/StoredFit" }
            text/csv:
              schema: { type: string, description: "With `Accept: text/csv`: the tidy parameter table of `swayid fit --format csv`, one row per parameter under the header `id,value,unit,sem,sem_residual,rel_sem,at_bound,fixed` (value and both SEMs in the parameter's unit, `1` for unitless; rel_sem the eq. 7 SEM over |value|; at_bound and fixed true or false); an empty cell where the JSON has null; shortest round-trip decimals." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Unprocessable" }
    get:
      summary: The fits of a group, oldest first
      operationId: listGroupFits
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: The fits.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/FitList" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }

  /v1/frfs:
    post:
      summary: Store FRF points to fit directly
      description: |
        FRF points given directly (a published or normative FRF, or one
        computed elsewhere), fitted with POST /v1/frfs/{id}/fits by the same
        weighted log error (eqs. 4–5) as a recording's FRF, without a VAF.
        The body is the JSON points document, or with `Content-Type:
        text/csv` a CSV table with the header `f_hz,re,im[,coherence]` or
        `f_hz,gain,phase_deg[,coherence]` (gain |H| unitless, phase in
        degrees; comma, semicolon or tab separated; lines starting with `#`
        are comments), its label and subject as query parameters (not
        accepted with JSON bodies: 400 on `query`). A point without coherence
        has γ² = 1. Frequencies must increase; at most 20 000 points, 0 <
        f_hz ≤ 500 000 Hz, 10⁻⁶ ≤ |H| ≤ 10⁶, γ² in [0, 1]. An error names the
        field (`points[k].im` in JSON, `im[k]` with its line in CSV). The
        points are checked before anything is stored and kept in the form
        given, every number exactly as posted.
      operationId: postFrf
      parameters:
        - { name: label, in: query, schema: { type: string, maxLength: 256 }, description: "CSV: free label." }
        - { name: mass_kg, in: query, schema: { type: number, minimum: 10, maximum: 300 }, description: "CSV: subject body mass, in kg (with height_m)." }
        - { name: height_m, in: query, schema: { type: number, minimum: 0.5, maximum: 2.5 }, description: "CSV: subject height, in m (with mass_kg)." }
        - { name: m_kg, in: query, schema: { type: number, minimum: 5, maximum: 300 }, description: "CSV: body mass above the ankles, in kg (with h_m, J_kgm2)." }
        - { name: h_m, in: query, schema: { type: number, minimum: 0.2, maximum: 1.5 }, description: "CSV: centre-of-mass height above the ankle, in m." }
        - { name: J_kgm2, in: query, schema: { type: number, minimum: 1, maximum: 500 }, description: "CSV: moment of inertia about the ankle, in kg·m²." }
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/FrfPointsDocument" }
            example:
              points:
                - { f_hz: 0.05, gain: 1.1, phase_deg: -10, coherence: 0.9 }
                - { f_hz: 0.15, gain: 1.2, phase_deg: -30, coherence: 0.9 }
              subject: { mass_kg: 75, height_m: 1.8 }
              label: normative
          text/csv:
            schema: { type: string }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "507": { $ref: "#/components/responses/InsufficientStorage" }
        "408": { $ref: "#/components/responses/RequestTimeout" }
        "201":
          description: Stored.
          headers:
            Location: { description: "/v1/frfs/{id}", schema: { type: string } }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/FrfPointsSummary" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/frfs/{id}:
    parameters:
      - { $ref: "#/components/parameters/FrfId" }
    get:
      summary: Stored FRF points, exactly as stored
      operationId: getFrf
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: The summary and the canonical points document.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/StoredFrfPoints" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
    delete:
      summary: Delete FRF points and their fits
      operationId: deleteFrf
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "507": { $ref: "#/components/responses/InsufficientStorage" }
        "204": { description: Deleted. }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }

  /v1/frfs/{id}/fits:
    parameters:
      - { $ref: "#/components/parameters/FrfId" }
    post:
      summary: Fit a model to stored FRF points and store the fit
      description: "The fit of POST /v1/recordings/{id}/fits on the points as given: the same subject (the request's, else the points'), fit options, cost (eqs. 4–5 with the points' coherences) and SEM (eq. 7); vaf_pct and vaf_measured_pct are null with a vaf_note (no time series). The FRF options (binning, points_per_decade, f_max_hz, detrend) are refused (422). The stored fit carries frf_id and is read through GET /v1/fits/{id} (its timeseries figures are 404)."
      operationId: postFrfFit
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/GroupFitRequest" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "507": { $ref: "#/components/responses/InsufficientStorage" }
        "408": { $ref: "#/components/responses/RequestTimeout" }
        "201":
          description: Fitted and stored.
          headers:
            Location: { description: "/v1/fits/{id}", schema: { type: string } }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/StoredFit" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Unprocessable" }
    get:
      summary: The fits of stored FRF points, oldest first
      operationId: listFrfFits
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: The fits.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/FitList" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }

  /v1/fits/{id}:
    parameters:
      - { $ref: "#/components/parameters/FitId" }
    get:
      summary: One stored fit (of a recording, a group or FRF points)
      description: "JSON by default; with `Accept: text/csv` the fit's parameter table (any other Accept gets JSON)."
      operationId: getFit
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: The fit.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/StoredFit" }
            text/csv:
              schema: { type: string, description: "With `Accept: text/csv`: the tidy parameter table of `swayid fit --format csv`, one row per parameter under the header `id,value,unit,sem,sem_residual,rel_sem,at_bound,fixed` (value and both SEMs in the parameter's unit, `1` for unitless; rel_sem the eq. 7 SEM over |value|; at_bound and fixed true or false); an empty cell where the JSON has null; shortest round-trip decimals." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }

  /v1/models:
    get:
      summary: The model families with their parameters, units, defaults and bounds
      description: "Defaults and bounds of stiffness-like parameters scale with m·g·h; they are resolved for the subject given (default: Pasma et al. 2017's reference subject m = 75 kg, h = 0.83 m, J = 66 kg·m²)."
      operationId: listModels
      parameters:
        - { name: mass_kg, in: query, schema: { type: number, minimum: 10, maximum: 300 }, description: "Body mass, in kg (with height_m)." }
        - { name: height_m, in: query, schema: { type: number, minimum: 0.5, maximum: 2.5 }, description: "Height, in m (with mass_kg)." }
        - { name: m_kg, in: query, schema: { type: number, minimum: 5, maximum: 300 }, description: "Mass above the ankles, in kg (with h_m, J_kgm2)." }
        - { name: h_m, in: query, schema: { type: number, minimum: 0.2, maximum: 1.5 }, description: "CoM height above the ankle, in m." }
        - { name: J_kgm2, in: query, schema: { type: number, minimum: 1, maximum: 500 }, description: "Moment of inertia about the ankle, in kg·m²." }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: The families.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/ModelList" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/joint-fits:
    post:
      summary: Fit one model jointly to several recordings or groups of one subject and store the joint fit
      description: "One member per condition (stimulus amplitude, sensory condition), each a stored recording (its FRF computed with the request's FRF options, fitted over the band chosen by harmonic as a single fit is) or a group (its averaged FRF, with its own FRF options). The parameters in per_condition (default: the model's sensory weight Wp) are estimated once per condition, the others once for all; fixed values apply to every condition. One bounded Levenberg–Marquardt search over the stacked weighted log errors of every condition (eqs. 4–5 summed over conditions), multi-start as a single fit; SEMs (eq. 7 and the residual one, the latter with each condition's own residual variance) from the stacked Jacobian; cost, VAF, stability and warnings per condition (condition_fits). The one subject is `subject` when given, else the members' own, which must agree (422 on `subject`). Per-condition values are at per_condition.{condition}.{parameter}. Deleting a member recording or group deletes the joint fits it is in. FRF documents (frf_id) are not yet members."
      operationId: postJointFit
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/JointFitRequest" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "507": { $ref: "#/components/responses/InsufficientStorage" }
        "408": { $ref: "#/components/responses/RequestTimeout" }
        "201":
          description: Fitted and stored.
          headers:
            Location: { description: "/v1/joint-fits/{id}", schema: { type: string } }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/StoredJointFit" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/joint-fits/{id}:
    parameters:
      - { name: id, in: path, required: true, schema: { type: string }, description: "Joint fit id (from POST /v1/joint-fits)." }
    get:
      summary: One stored joint fit
      operationId: getJointFit
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: The joint fit.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/StoredJointFit" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }

  /v1/frf-comparisons:
    post:
      summary: Whether two sets of FRFs differ (permutation test across subjects)
      description: |
        Sets a and b (two conditions, two groups of subjects), each member a
        stored recording (its FRF computed with the request's FRF options),
        stored FRF points (as given) or a group, which stands for each of its
        member recordings (their FRFs computed with the group's own FRF
        options): comparing two groups compares their subjects. Per frequency
        the squared two-sample t of the sets' mean log H (log gain and phase
        together, in units of the pooled scatter), over the band their sum;
        p-values from relabellings of the subjects (every split when there
        are no more than `permutations`, exact; else seeded random ones).
        The band test is the one test of "do the sets differ"; per-frequency
        p-values are Holm-adjusted (p_holm, the `reject` decision; family-wise
        error rate α) with Benjamini–Hochberg q-values beside them for
        exploration (docs/frf-statistics.md). Every FRF must be on one
        frequency grid. The same document as `swayid compare-frfs`; nothing
        is stored. An unknown id is a 422 naming the member's field
        (a[1].recording_id); an error about one FRF of a group names the
        group's member field.
      operationId: postFrfComparison
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/FrfComparisonRequest" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "408": { $ref: "#/components/responses/RequestTimeout" }
        "200":
          description: The comparison.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/FrfComparison" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/frf-distances:
    post:
      summary: How far one FRF lies from a reference group (Mahalanobis per frequency)
      description: |
        Per frequency the Mahalanobis distance of the FRF's (log gain, phase)
        to the reference members' mean, in units of their covariance (the
        idea of the Eurobench posture benchmarks' human-likeness score, on
        log H); over the band the root mean square (about √2 for a new member
        of the reference population). The FRF is one recording or one stored
        FRF points document; the reference members are as in
        POST /v1/frf-comparisons (a group stands for its members), at least
        three FRFs on the FRF's frequency grid. The same document as
        `swayid frf-distance`; nothing is stored.
      operationId: postFrfDistance
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/FrfDistanceRequest" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "408": { $ref: "#/components/responses/RequestTimeout" }
        "200":
          description: The distance.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/FrfDistance" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/simulations:
    post:
      summary: Simulate the balance loop driven by a PRTS
      description: "The time-domain independent-channel loop (optionally with pink noise) → a recording in the canonical shape, checked and summarised like a posted one (cycles, odd-harmonic check, even-harmonic shares). With `store: true` it is stored (201 + Location) and the answer is its summary, as for a CSV upload; otherwise 200 with the summary alone. `?include=recording` adds the simulated recording to either answer."
      operationId: postSimulation
      parameters:
        - { name: include, in: query, schema: { type: string, enum: [recording] }, description: "recording: the answer carries the simulated recording (all samples) beside the summary." }
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/SimulationRequest" }
            example: { subject: { mass_kg: 75, height_m: 1.8 }, cycles: 2, sample_rate_hz: 20, store: true, label: s01 }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "507": { $ref: "#/components/responses/InsufficientStorage" }
        "408": { $ref: "#/components/responses/RequestTimeout" }
        "200":
          description: Simulated, not stored; the recording only with `?include=recording`.
          content:
            application/json:
              schema:
                type: object
                required: [summary]
                additionalProperties: false
                properties:
                  summary: { $ref: "#/components/schemas/RecordingSummary/properties/summary" }
                  recording: { $ref: "#/components/schemas/Recording" }
        "201":
          description: Simulated and stored; the summary, and the recording with `?include=recording`.
          headers:
            Location: { description: "/v1/recordings/{id}", schema: { type: string } }
          content:
            application/json:
              schema:
                oneOf:
                  - { $ref: "#/components/schemas/StoredRecording" }
                  - allOf:
                      - { $ref: "#/components/schemas/RecordingSummary" }
                      - { not: { required: [recording] } }
        "400": { $ref: "#/components/responses/BadRequest" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/coordination:
    post:
      summary: Postural coordination of a stepped-sine trial
      description: |
        Per frequency step (located as GET /v1/stimuli/stepped-sine lays the
        steps out, shifted by start_s; the first skip_periods periods of each
        skipped as transient): amplitude and phase of the ankle and the hip at
        the step frequency (DFT over the analysed whole periods), their
        relative phase ankle − hip from the Hilbert analytic signals (circular
        mean and circular SD √(−2 ln R̄) over the per-period means), the mean
        per-period maximum and minimum of each joint, and the mode (in-phase
        when |relative phase| < 90°, else anti-phase); and the transition
        frequency, the first step whose mode differs from the first step's.
        The same document as `swayid coordination --format json`.
      operationId: postCoordination
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/CoordinationRequest" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "408": { $ref: "#/components/responses/RequestTimeout" }
        "200":
          description: The coordination per step.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/CoordinationDocument" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/plots/coordination.svg:
    post:
      summary: Relative phase of a stepped-sine trial against step frequency (SVG)
      description: "The body of POST /v1/coordination, analysed the same way and drawn as the figure of `swayid coordination --plot`: the ankle − hip relative phase of every step (circular mean, in degrees) against its frequency (Hz), with ± circular SD error bars and the ±90° boundaries between in-phase and anti-phase."
      operationId: postCoordinationPlotSvg
      parameters:
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/CoordinationRequest" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "408": { $ref: "#/components/responses/RequestTimeout" }
        "200":
          description: "The figure."
          content:
            image/svg+xml:
              schema: { type: string, description: "An SVG document (text drawn in DejaVu Sans)." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/plots/coordination.png:
    post:
      summary: Relative phase of a stepped-sine trial against step frequency (PNG)
      description: "The body of POST /v1/coordination, analysed the same way and drawn as the figure of `swayid coordination --plot`: the ankle − hip relative phase of every step (circular mean, in degrees) against its frequency (Hz), with ± circular SD error bars and the ±90° boundaries between in-phase and anti-phase."
      operationId: postCoordinationPlotPng
      parameters:
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/CoordinationRequest" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "408": { $ref: "#/components/responses/RequestTimeout" }
        "200":
          description: "The figure."
          content:
            image/png:
              schema: { type: string, description: "A PNG image; pixels = size in px × dpi/96." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/plots/coordination.pdf:
    post:
      summary: Relative phase of a stepped-sine trial against step frequency (PDF)
      description: "The body of POST /v1/coordination, analysed the same way and drawn as the figure of `swayid coordination --plot`: the ankle − hip relative phase of every step (circular mean, in degrees) against its frequency (Hz), with ± circular SD error bars and the ±90° boundaries between in-phase and anti-phase."
      operationId: postCoordinationPlotPdf
      parameters:
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/CoordinationRequest" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/Forbidden" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "408": { $ref: "#/components/responses/RequestTimeout" }
        "200":
          description: "The figure."
          content:
            application/pdf:
              schema: { type: string, description: "A one-page PDF of the figure's size, the font embedded." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/recordings/{id}/frf.svg:
    parameters:
      - { $ref: "#/components/parameters/RecordingId" }
    get:
      summary: Bode plot of a recording's FRF (SVG)
      description: "Gain (log-log) with its 95 % bars, phase (deg, ticks on multiples of 45°) with its bars, and coherence against frequency (Hz); the FRF of GET /v1/recordings/{id}/frf with the same FRF query parameters, shown up to f_max_hz when given, else up to the default fit band's 2.05 Hz."
      operationId: getFrfSvg
      parameters:
        - { name: binning, in: query, schema: { type: string, enum: [none, peterka, log], default: none }, description: "none: every odd harmonic; peterka: Peterka's overlapping frequency groups; log: about points_per_decade points per decade." }
        - { name: points_per_decade, in: query, schema: { type: number, minimum: 1, maximum: 1000, default: 10 }, description: "With binning=log." }
        - { name: f_max_hz, in: query, schema: { type: number, exclusiveMinimum: 0 }, description: "Highest frequency analysed, in Hz (default: all excited harmonics below Nyquist); also the highest plotted unless f_max says otherwise." }
        - { $ref: "#/components/parameters/FrfDetrend" }
        - { $ref: "#/components/parameters/FigureFMax" }
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            image/svg+xml:
              schema: { type: string, description: "An SVG document (text drawn in DejaVu Sans)." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/recordings/{id}/frf.png:
    parameters:
      - { $ref: "#/components/parameters/RecordingId" }
    get:
      summary: Bode plot of a recording's FRF (PNG)
      description: "Gain (log-log) with its 95 % bars, phase (deg, ticks on multiples of 45°) with its bars, and coherence against frequency (Hz); the FRF of GET /v1/recordings/{id}/frf with the same FRF query parameters, shown up to f_max_hz when given, else up to the default fit band's 2.05 Hz."
      operationId: getFrfPng
      parameters:
        - { name: binning, in: query, schema: { type: string, enum: [none, peterka, log], default: none }, description: "none: every odd harmonic; peterka: Peterka's overlapping frequency groups; log: about points_per_decade points per decade." }
        - { name: points_per_decade, in: query, schema: { type: number, minimum: 1, maximum: 1000, default: 10 }, description: "With binning=log." }
        - { name: f_max_hz, in: query, schema: { type: number, exclusiveMinimum: 0 }, description: "Highest frequency analysed, in Hz (default: all excited harmonics below Nyquist); also the highest plotted unless f_max says otherwise." }
        - { $ref: "#/components/parameters/FrfDetrend" }
        - { $ref: "#/components/parameters/FigureFMax" }
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            image/png:
              schema: { type: string, description: "A PNG image; pixels = size in px × dpi/96." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/recordings/{id}/frf.pdf:
    parameters:
      - { $ref: "#/components/parameters/RecordingId" }
    get:
      summary: Bode plot of a recording's FRF (PDF)
      description: "Gain (log-log) with its 95 % bars, phase (deg, ticks on multiples of 45°) with its bars, and coherence against frequency (Hz); the FRF of GET /v1/recordings/{id}/frf with the same FRF query parameters, shown up to f_max_hz when given, else up to the default fit band's 2.05 Hz."
      operationId: getFrfPdf
      parameters:
        - { name: binning, in: query, schema: { type: string, enum: [none, peterka, log], default: none }, description: "none: every odd harmonic; peterka: Peterka's overlapping frequency groups; log: about points_per_decade points per decade." }
        - { name: points_per_decade, in: query, schema: { type: number, minimum: 1, maximum: 1000, default: 10 }, description: "With binning=log." }
        - { name: f_max_hz, in: query, schema: { type: number, exclusiveMinimum: 0 }, description: "Highest frequency analysed, in Hz (default: all excited harmonics below Nyquist); also the highest plotted unless f_max says otherwise." }
        - { $ref: "#/components/parameters/FrfDetrend" }
        - { $ref: "#/components/parameters/FigureFMax" }
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            application/pdf:
              schema: { type: string, description: "A one-page PDF of the figure's size, the font embedded." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/groups/{id}/frf.svg:
    parameters:
      - { $ref: "#/components/parameters/GroupId" }
    get:
      summary: Bode plot of a group's averaged FRF (SVG)
      description: "Gain, phase (deg) and mean coherence of the averaged FRF against frequency (Hz), with the members' spread (spread=sd or ci95) drawn as a labelled band."
      operationId: getGroupFrfSvg
      parameters:
        - { $ref: "#/components/parameters/FigureFMax" }
        - { $ref: "#/components/parameters/FigureSpread" }
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            image/svg+xml:
              schema: { type: string, description: "An SVG document (text drawn in DejaVu Sans)." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/groups/{id}/frf.png:
    parameters:
      - { $ref: "#/components/parameters/GroupId" }
    get:
      summary: Bode plot of a group's averaged FRF (PNG)
      description: "Gain, phase (deg) and mean coherence of the averaged FRF against frequency (Hz), with the members' spread (spread=sd or ci95) drawn as a labelled band."
      operationId: getGroupFrfPng
      parameters:
        - { $ref: "#/components/parameters/FigureFMax" }
        - { $ref: "#/components/parameters/FigureSpread" }
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            image/png:
              schema: { type: string, description: "A PNG image; pixels = size in px × dpi/96." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/groups/{id}/frf.pdf:
    parameters:
      - { $ref: "#/components/parameters/GroupId" }
    get:
      summary: Bode plot of a group's averaged FRF (PDF)
      description: "Gain, phase (deg) and mean coherence of the averaged FRF against frequency (Hz), with the members' spread (spread=sd or ci95) drawn as a labelled band."
      operationId: getGroupFrfPdf
      parameters:
        - { $ref: "#/components/parameters/FigureFMax" }
        - { $ref: "#/components/parameters/FigureSpread" }
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            application/pdf:
              schema: { type: string, description: "A one-page PDF of the figure's size, the font embedded." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/fits/{id}/bode.svg:
    parameters:
      - { $ref: "#/components/parameters/FitId" }
    get:
      summary: Bode plot of a stored fit (SVG)
      description: "The FRF the fit was fitted to (the recording's, with the fit request's FRF options, or the group's averaged FRF with its spread) with the model curve, the fit band shaded, and a panel of the parameters ± SEM (eq. 7, to 2 significant figures of the SEM, with units; unidentified and at-bound parameters marked), VAF and the result's warnings. Shown over the fit band unless f_max says otherwise."
      operationId: getFitBodeSvg
      parameters:
        - { $ref: "#/components/parameters/FigureFMax" }
        - { $ref: "#/components/parameters/FigureSpread" }
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            image/svg+xml:
              schema: { type: string, description: "An SVG document (text drawn in DejaVu Sans)." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/fits/{id}/bode.png:
    parameters:
      - { $ref: "#/components/parameters/FitId" }
    get:
      summary: Bode plot of a stored fit (PNG)
      description: "The FRF the fit was fitted to (the recording's, with the fit request's FRF options, or the group's averaged FRF with its spread) with the model curve, the fit band shaded, and a panel of the parameters ± SEM (eq. 7, to 2 significant figures of the SEM, with units; unidentified and at-bound parameters marked), VAF and the result's warnings. Shown over the fit band unless f_max says otherwise."
      operationId: getFitBodePng
      parameters:
        - { $ref: "#/components/parameters/FigureFMax" }
        - { $ref: "#/components/parameters/FigureSpread" }
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            image/png:
              schema: { type: string, description: "A PNG image; pixels = size in px × dpi/96." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/fits/{id}/bode.pdf:
    parameters:
      - { $ref: "#/components/parameters/FitId" }
    get:
      summary: Bode plot of a stored fit (PDF)
      description: "The FRF the fit was fitted to (the recording's, with the fit request's FRF options, or the group's averaged FRF with its spread) with the model curve, the fit band shaded, and a panel of the parameters ± SEM (eq. 7, to 2 significant figures of the SEM, with units; unidentified and at-bound parameters marked), VAF and the result's warnings. Shown over the fit band unless f_max says otherwise."
      operationId: getFitBodePdf
      parameters:
        - { $ref: "#/components/parameters/FigureFMax" }
        - { $ref: "#/components/parameters/FigureSpread" }
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            application/pdf:
              schema: { type: string, description: "A one-page PDF of the figure's size, the font embedded." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/fits/{id}/timeseries.svg:
    parameters:
      - { $ref: "#/components/parameters/FitId" }
    get:
      summary: Cycle-averaged stimulus and response with the fitted model's response (SVG)
      description: "The comparison the VAF (eq. 6) scores, over one cycle (time in s, angles in deg); for a group fit the means of the members' cycle averages."
      operationId: getFitTimeseriesSvg
      parameters:
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            image/svg+xml:
              schema: { type: string, description: "An SVG document (text drawn in DejaVu Sans)." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/fits/{id}/timeseries.png:
    parameters:
      - { $ref: "#/components/parameters/FitId" }
    get:
      summary: Cycle-averaged stimulus and response with the fitted model's response (PNG)
      description: "The comparison the VAF (eq. 6) scores, over one cycle (time in s, angles in deg); for a group fit the means of the members' cycle averages."
      operationId: getFitTimeseriesPng
      parameters:
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            image/png:
              schema: { type: string, description: "A PNG image; pixels = size in px × dpi/96." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/fits/{id}/timeseries.pdf:
    parameters:
      - { $ref: "#/components/parameters/FitId" }
    get:
      summary: Cycle-averaged stimulus and response with the fitted model's response (PDF)
      description: "The comparison the VAF (eq. 6) scores, over one cycle (time in s, angles in deg); for a group fit the means of the members' cycle averages."
      operationId: getFitTimeseriesPdf
      parameters:
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            application/pdf:
              schema: { type: string, description: "A one-page PDF of the figure's size, the font embedded." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/plots/bode.svg:
    get:
      summary: Bode plot of several recordings, groups and fits overlaid (SVG)
      description: "One figure with a legend: every listed recording's FRF, group's mean (with spread) and fit (model curve, parameter panel), in the order recordings, groups, fits; 1 to 12 ids in all."
      operationId: getOverlayBodeSvg
      parameters:
        - { name: fits, in: query, schema: { type: string }, description: "Comma-separated fit ids: each fit's model curve on the FRF it was fitted to, with its parameter panel." }
        - { name: groups, in: query, schema: { type: string }, description: "Comma-separated group ids: each group's mean FRF with the spread as a band." }
        - { name: recordings, in: query, schema: { type: string }, description: "Comma-separated recording ids: each recording's FRF (with the FRF query options)." }
        - { name: binning, in: query, schema: { type: string, enum: [none, peterka, log], default: none }, description: "none: every odd harmonic; peterka: Peterka's overlapping frequency groups; log: about points_per_decade points per decade." }
        - { name: points_per_decade, in: query, schema: { type: number, minimum: 1, maximum: 1000, default: 10 }, description: "With binning=log." }
        - { name: f_max_hz, in: query, schema: { type: number, exclusiveMinimum: 0 }, description: "Highest frequency analysed, in Hz (default: all excited harmonics below Nyquist); also the highest plotted unless f_max says otherwise." }
        - { $ref: "#/components/parameters/FrfDetrend" }
        - { $ref: "#/components/parameters/FigureFMax" }
        - { $ref: "#/components/parameters/FigureSpread" }
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            image/svg+xml:
              schema: { type: string, description: "An SVG document (text drawn in DejaVu Sans)." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/plots/bode.png:
    get:
      summary: Bode plot of several recordings, groups and fits overlaid (PNG)
      description: "One figure with a legend: every listed recording's FRF, group's mean (with spread) and fit (model curve, parameter panel), in the order recordings, groups, fits; 1 to 12 ids in all."
      operationId: getOverlayBodePng
      parameters:
        - { name: fits, in: query, schema: { type: string }, description: "Comma-separated fit ids: each fit's model curve on the FRF it was fitted to, with its parameter panel." }
        - { name: groups, in: query, schema: { type: string }, description: "Comma-separated group ids: each group's mean FRF with the spread as a band." }
        - { name: recordings, in: query, schema: { type: string }, description: "Comma-separated recording ids: each recording's FRF (with the FRF query options)." }
        - { name: binning, in: query, schema: { type: string, enum: [none, peterka, log], default: none }, description: "none: every odd harmonic; peterka: Peterka's overlapping frequency groups; log: about points_per_decade points per decade." }
        - { name: points_per_decade, in: query, schema: { type: number, minimum: 1, maximum: 1000, default: 10 }, description: "With binning=log." }
        - { name: f_max_hz, in: query, schema: { type: number, exclusiveMinimum: 0 }, description: "Highest frequency analysed, in Hz (default: all excited harmonics below Nyquist); also the highest plotted unless f_max says otherwise." }
        - { $ref: "#/components/parameters/FrfDetrend" }
        - { $ref: "#/components/parameters/FigureFMax" }
        - { $ref: "#/components/parameters/FigureSpread" }
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            image/png:
              schema: { type: string, description: "A PNG image; pixels = size in px × dpi/96." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

  /v1/plots/bode.pdf:
    get:
      summary: Bode plot of several recordings, groups and fits overlaid (PDF)
      description: "One figure with a legend: every listed recording's FRF, group's mean (with spread) and fit (model curve, parameter panel), in the order recordings, groups, fits; 1 to 12 ids in all."
      operationId: getOverlayBodePdf
      parameters:
        - { name: fits, in: query, schema: { type: string }, description: "Comma-separated fit ids: each fit's model curve on the FRF it was fitted to, with its parameter panel." }
        - { name: groups, in: query, schema: { type: string }, description: "Comma-separated group ids: each group's mean FRF with the spread as a band." }
        - { name: recordings, in: query, schema: { type: string }, description: "Comma-separated recording ids: each recording's FRF (with the FRF query options)." }
        - { name: binning, in: query, schema: { type: string, enum: [none, peterka, log], default: none }, description: "none: every odd harmonic; peterka: Peterka's overlapping frequency groups; log: about points_per_decade points per decade." }
        - { name: points_per_decade, in: query, schema: { type: number, minimum: 1, maximum: 1000, default: 10 }, description: "With binning=log." }
        - { name: f_max_hz, in: query, schema: { type: number, exclusiveMinimum: 0 }, description: "Highest frequency analysed, in Hz (default: all excited harmonics below Nyquist); also the highest plotted unless f_max says otherwise." }
        - { $ref: "#/components/parameters/FrfDetrend" }
        - { $ref: "#/components/parameters/FigureFMax" }
        - { $ref: "#/components/parameters/FigureSpread" }
        - { $ref: "#/components/parameters/FigureSize" }
        - { $ref: "#/components/parameters/FigureFontSize" }
        - { $ref: "#/components/parameters/FigureDpi" }
      responses:
        "401": { $ref: "#/components/responses/Unauthorized" }
        "421": { $ref: "#/components/responses/Misdirected" }
        "414": { $ref: "#/components/responses/UriTooLong" }
        "431": { $ref: "#/components/responses/HeadersTooLarge" }
        "500": { $ref: "#/components/responses/InternalError" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "504": { $ref: "#/components/responses/JobTimeout" }
        "200":
          description: "The figure."
          content:
            application/pdf:
              schema: { type: string, description: "A one-page PDF of the figure's size, the font embedded." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "404": { $ref: "#/components/responses/NotFound" }
        "422": { $ref: "#/components/responses/Unprocessable" }

components:
  securitySchemes:
    bearerToken:
      type: http
      scheme: bearer
      description: |
        With `swayid serve --auth tokens`: `Authorization: Bearer swayid_<id>_<secret>`,
        a token made by `swayid token create --scope read|write|admin` (only a
        salted hash is stored; `swayid token list|revoke` manage them; there is
        no HTTP endpoint for tokens). Scopes nest (admin ⊃ write ⊃ read): read
        for GET, write for POST, admin for DELETE. Missing, unknown or revoked:
        401 with `WWW-Authenticate: Bearer`; too small a scope: 403. Without
        `--auth tokens` (the default, allowed on loopback addresses only) no
        token is needed and none is checked.

  parameters:
    FrfDetrend:
      name: detrend
      in: query
      schema: { type: string, enum: [none, mean, linear], default: mean }
      description: "What is taken out of the response before its spectra, as for GET /v1/recordings/{id}/frf: none; mean; linear (one line over the whole analysed span, its slope from the means of the analysed cycles). The recordings drawn use it; a fit is drawn on the FRF it was fitted to (its own detrend)."
    FigureSize:
      name: size
      in: query
      schema: { type: string, pattern: "^[0-9.]+[xX×][0-9.]+(px|mm|cm|in)?$", default: "960x720" }
      description: "Figure size WIDTHxHEIGHT in px (1/96 in) unless mm, cm or in follows, e.g. 180x120mm; 120 to 8000 px each side. Default 960x720 (Bode), 960x540 (time plot)."
    FigureFontSize:
      name: font_size
      in: query
      schema: { type: number, minimum: 4, maximum: 40, default: 10 }
      description: "Size of tick labels and legend text in pt (titles are larger)."
    FigureDpi:
      name: dpi
      in: query
      schema: { type: number, minimum: 24, maximum: 1200, default: 96 }
      description: "PNG resolution in dots per inch (pixels = size in px × dpi/96; at most 64 million pixels)."
    FigureFMax:
      name: f_max
      in: query
      schema: { type: string }
      description: "Highest frequency shown, in Hz, or `all` for every point up to Nyquist. Default: the fit band when a fit is shown, else f_max_hz when given, else the default fit band (2.05 Hz)."
    FigureSpread:
      name: spread
      in: query
      schema: { type: string, enum: [sd, ci95], default: sd }
      description: "A group's between-subject spread: sd (mean ± 1 SD) or ci95 (95 % confidence interval of the mean, Student's t with n − 1 degrees of freedom)."
    RecordingId:
      name: id
      in: path
      required: true
      schema: { type: string }
      description: Recording id (from POST /v1/recordings).
    GroupId:
      name: id
      in: path
      required: true
      schema: { type: string }
      description: Group id (from POST /v1/groups).
    FitId:
      name: id
      in: path
      required: true
      schema: { type: string }
      description: Fit id (from POST /v1/recordings/{id}/fits, /v1/groups/{id}/fits or /v1/frfs/{id}/fits).
    FrfId:
      name: id
      in: path
      required: true
      schema: { type: string }
      description: FRF points id (from POST /v1/frfs).

  responses:
    Unauthorized:
      description: "With `--auth tokens`: the request carried no `Authorization: Bearer` token, or one that is malformed, unknown or revoked."
      headers:
        WWW-Authenticate: { description: "`Bearer realm=\"swayid\"`, with `error=\"invalid_token\"` for a token that does not authorise (RFC 6750).", schema: { type: string } }
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    Forbidden:
      description: "With `--auth tokens`: the token is valid but its scope is too small (read for GET, write for POST, admin for DELETE); the detail names the scope needed. With or without tokens: a POST or DELETE from a page of another origin (`Origin` neither this server's nor a `--cors-origin`; `field` is `Origin`)."
      headers:
        WWW-Authenticate: { description: "`Bearer realm=\"swayid\", error=\"insufficient_scope\", scope=\"…\"`.", schema: { type: string } }
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    Misdirected:
      description: "The Host header names a host this server does not answer for (`swayid serve --allowed-host`; default localhost and the bound address): the defence against pages on other sites reaching the service by DNS rebinding. `field` is `Host`."
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    BadRequest:
      description: A request body that cannot be parsed at all (JSON or CSV syntax, cut off, trailing data), or a query string or path that is not valid (types, missing or unknown parameters, an id that is not valid).
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    NotFound:
      description: No recording, group or fit with this id (or no such path).
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    PayloadTooLarge:
      description: Request body larger than the server's limit (`swayid serve --body-limit-mib`, default 64 MiB). A body whose `Content-Length` exceeds it is refused before any of it is read; a chunked body, as soon as it passes the limit.
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    UnsupportedMediaType:
      description: Content-Type missing or not one this operation accepts.
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    Conflict:
      description: The request conflicts with what is stored (deleting a recording that a group uses).
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    Unprocessable:
      description: A body that parses but cannot be used - wrong types, unknown or missing fields, a JSON array where an object is expected, values out of range (e.g. too few cycles, stimulus not odd-harmonic, non-finite values) - or query values out of range.
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }

    RequestTimeout:
      description: The request body did not arrive within `swayid serve --body-timeout-s` (default 60 s).
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    UriTooLong:
      description: Path and query longer than 8 KiB.
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    HeadersTooLarge:
      description: Request headers larger than 32 KiB in all.
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    InternalError:
      description: The server's fault. The body says "internal error" with the request id; the detail is in the server's log.
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    Unavailable:
      description: "Try again after `Retry-After` seconds: the heavy-work queue is full (`--max-queued-jobs`), no request-body buffer was free within the body timeout (`--max-buffered-bodies`), the store cannot take writes now (nothing was stored), or (for /readyz) the server is not ready."
      headers:
        Retry-After: { description: Seconds to wait before retrying., schema: { type: integer } }
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    JobTimeout:
      description: The request's heavy work ran past `swayid serve --job-timeout-s` (default 30 s) and was cancelled; nothing was stored.
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    InsufficientStorage:
      description: The store is out of space; nothing was stored.
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }

  schemas:
    Problem:
      type: object
      description: RFC 9457 problem details.
      required: [type, title, status, detail]
      properties:
        type:
          type: string
          description: "Problem type URI, `urn:swayid:problem:{kind}`."
          enum:
            - urn:swayid:problem:malformed-request
            - urn:swayid:problem:not-found
            - urn:swayid:problem:method-not-allowed
            - urn:swayid:problem:conflict
            - urn:swayid:problem:payload-too-large
            - urn:swayid:problem:unsupported-media-type
            - urn:swayid:problem:invalid-input
            - urn:swayid:problem:internal
            - urn:swayid:problem:request-timeout
            - urn:swayid:problem:uri-too-long
            - urn:swayid:problem:headers-too-large
            - urn:swayid:problem:overloaded
            - urn:swayid:problem:store-unavailable
            - urn:swayid:problem:job-timeout
            - urn:swayid:problem:insufficient-storage
            - urn:swayid:problem:unauthorized
            - urn:swayid:problem:forbidden
            - urn:swayid:problem:misdirected-request
        title: { type: string, description: HTTP reason phrase of the status. }
        status: { type: integer, enum: [400, 401, 403, 404, 405, 408, 409, 413, 414, 415, 421, 422, 431, 500, 503, 504, 507] }
        request_id: { type: string, description: "On 500: the request's id, as in the `x-request-id` response header and the server's log." }
        detail: { type: string, description: "What was wrong and what is allowed." }
        field:
          type: string
          description: "The offending input: a JSON path into the body (`subject.mass_kg`, `stimulus[12]`), a query parameter, a CSV column, `Content-Type`, or `id`."

    Health:
      type: object
      required: [status, version]
      properties:
        status: { const: ok }
        version: { type: string, description: swayid version. }

    AngleUnit:
      type: string
      enum: [deg, rad]
      default: deg
      description: Angle unit of a series or amplitude.

    PrtsSpec:
      type: object
      description: The complete description of one PRTS.
      required: [order, state_duration_s, start_state, invert]
      additionalProperties: false
      properties:
        order: { type: integer, minimum: 2, maximum: 7, description: "Shift-register stages n; 3^n − 1 states." }
        state_duration_s: { type: number, exclusiveMinimum: 0, description: "State duration, in s." }
        feedback: { type: array, items: { type: integer, minimum: -1, maximum: 2 }, description: "Feedback coefficients, one per stage (2 is read as −1)." }
        seed: { type: array, items: { type: integer, minimum: -1, maximum: 2 }, description: "Initial register contents, one per stage." }
        start_state: { type: integer, minimum: 0, description: "0-based circular shift of the sequence." }
        invert: { type: boolean, description: "Sign inverted." }

    SignalDocument:
      type: object
      description: A generated PRTS signal with its timing and excited frequencies.
      required: [spec, unit, sample_rate_hz, samples, states_in_period, samples_per_state, cycle_samples,
                 cycles, lead_in_samples, lead_out_samples, period_s, fundamental_hz,
                 excited_frequencies_hz, time_s, velocity, position]
      properties:
        spec: { $ref: "#/components/schemas/PrtsSpec" }
        unit: { $ref: "#/components/schemas/AngleUnit" }
        sample_rate_hz: { type: number, description: "Sample rate, in Hz." }
        samples: { type: integer, minimum: 1, description: "Length of each series." }
        states_in_period: { type: integer, description: "3^order − 1." }
        samples_per_state: { type: integer, minimum: 1 }
        cycle_samples: { type: integer, minimum: 1, description: "Samples in one period." }
        cycles: { type: integer, minimum: 1 }
        lead_in_samples: { type: integer, minimum: 0 }
        lead_out_samples: { type: integer, minimum: 0 }
        period_s: { type: number, description: "Period, in s." }
        fundamental_hz: { type: number, description: "1 / period, in Hz." }
        excited_frequencies_hz: { type: array, items: { type: number }, description: "Odd harmonics of the fundamental below Nyquist, in Hz." }
        time_s: { type: array, items: { type: number }, description: "Sample times, in s." }
        velocity: { type: array, items: { type: number }, description: "Tilt velocity, in unit/s." }
        position: { type: array, items: { type: number }, description: "Tilt angle, in unit." }

    CoordinationRequest:
      type: object
      additionalProperties: false
      required: [sample_rate_hz, steps]
      description: "The joint angles as two series (ankle and hip), or the hip and shoulder markers they are computed from (markers)."
      oneOf:
        - { required: [ankle, hip], not: { required: [markers] } }
        - { required: [markers], not: { anyOf: [ { required: [ankle] }, { required: [hip] } ] } }
      properties:
        sample_rate_hz: { type: number, minimum: 0.001, maximum: 1000000, description: "Sample rate, in Hz." }
        unit: { $ref: "#/components/schemas/AngleUnit" }
        ankle: { type: array, items: { type: number, minimum: -1000000, maximum: 1000000 }, description: "Ankle angle, in unit." }
        hip: { type: array, items: { type: number, minimum: -1000000, maximum: 1000000 }, description: "Hip angle, in unit (as many samples as ankle)." }
        markers:
          type: object
          additionalProperties: false
          required: [hip_ap_m, shoulder_ap_m, hip_height_m, shoulder_height_m, height_m]
          description: "Hip and shoulder markers instead of ankle and hip: the ankle angle is the legs' angle from the vertical, asin(hip_ap_m / hip_height_m); the hip angle the trunk's relative to the legs, on Winter's (1990) chain (hip joint 0.491·height_m above the ankle), as for body sway from markers. The document's angles are in unit."
          properties:
            hip_ap_m: { type: array, items: { type: number }, description: "Anterior–posterior displacement of the hip marker from the ankle vertical, in m, one value per sample." }
            shoulder_ap_m: { type: array, items: { type: number }, description: "Anterior–posterior displacement of the shoulder marker, in m (as many samples as hip_ap_m)." }
            hip_height_m: { type: number, exclusiveMinimum: 0, description: "Height of the hip marker above the ankle axis when upright, in m." }
            shoulder_height_m: { type: number, exclusiveMinimum: 0, description: "Height of the shoulder marker above the ankle axis when upright, in m (above the hip joint and the hip marker)." }
            height_m: { type: number, exclusiveMinimum: 0, description: "Body height, in m (sets the hip joint's position)." }
        steps: { type: string, description: "Step frequencies as played, in Hz: start:stop:step (e.g. 0.1:0.65:0.05) or comma separated; at most 1000." }
        periods: { type: integer, minimum: 1, default: 10, description: "Whole periods played at each step." }
        ramp_periods: { type: number, minimum: 0, default: 0, description: "Cycles of the frequency ramp between steps, as played." }
        skip_periods: { type: integer, minimum: 0, default: 1, description: "Leading periods of each step left out as transient (fewer than periods)." }
        start_s: { type: number, minimum: 0, default: 0, description: "When the first step starts in the series, in s." }

    CoordinationDocument:
      type: object
      required: [unit, sample_rate_hz, skip_periods, steps, transition_frequency_hz]
      properties:
        unit: { $ref: "#/components/schemas/AngleUnit" }
        sample_rate_hz: { type: number, description: "Sample rate, in Hz." }
        skip_periods: { type: integer, minimum: 0 }
        transition_frequency_hz: { type: [number, "null"], description: "The first step frequency whose mode differs from the first step's, in Hz; null when the mode never changes." }
        steps:
          type: array
          items:
            type: object
            required: [frequency_hz, analysed_from_s, periods_analysed, ankle, hip, relative_phase_deg, relative_phase_sd_deg, dft_relative_phase_deg, mode]
            properties:
              frequency_hz: { type: number, description: "Step frequency, in Hz." }
              analysed_from_s: { type: number, description: "Start of the analysed periods, in s." }
              periods_analysed: { type: integer, minimum: 1 }
              ankle: { type: object, required: [amplitude, phase_deg, mean_max, mean_min, peak_to_peak],
                    properties: {
                      amplitude: { type: number, description: "Zero-to-peak amplitude at the step frequency, in unit." },
                      phase_deg: { type: number, description: "Phase of amplitude·cos(2π f (t − step start) + phase), in degrees." },
                      mean_max: { type: number, description: "Mean of each analysed period's maximum, in unit." },
                      mean_min: { type: number, description: "Mean of each analysed period's minimum, in unit." },
                      peak_to_peak: { type: number, description: "mean_max − mean_min, in unit." } } }
              hip: { type: object, required: [amplitude, phase_deg, mean_max, mean_min, peak_to_peak],
                    properties: {
                      amplitude: { type: number, description: "Zero-to-peak amplitude at the step frequency, in unit." },
                      phase_deg: { type: number, description: "Phase of amplitude·cos(2π f (t − step start) + phase), in degrees." },
                      mean_max: { type: number, description: "Mean of each analysed period's maximum, in unit." },
                      mean_min: { type: number, description: "Mean of each analysed period's minimum, in unit." },
                      peak_to_peak: { type: number, description: "mean_max − mean_min, in unit." } } }
              relative_phase_deg: { type: number, description: "Circular mean of the per-period mean ankle − hip Hilbert phase, in degrees, in (−180, 180]." }
              relative_phase_sd_deg: { type: number, minimum: 0, description: "Circular SD √(−2 ln R̄) of the per-period means, in degrees." }
              dft_relative_phase_deg: { type: number, description: "Ankle − hip phase of the DFT at the step frequency, in degrees." }
              mode: { type: string, enum: [in-phase, anti-phase], description: "in-phase when |relative_phase_deg| < 90." }

    StimulusDocument:
      type: object
      description: |
        A designed stimulus (GET /v1/stimuli/…) with the series and fields of
        SignalDocument a lab plays (time_s, velocity, position,
        excited_frequencies_hz), its design, its crest factor and the peak
        velocity and acceleration the platform must deliver.
      required: [design, unit, sample_rate_hz, samples, excited_frequencies_hz, crest_factor,
                 peak_velocity, peak_acceleration, platform, time_s, velocity, position]
      properties:
        design:
          type: object
          description: "The design as requested: `kind` (multisine, sum-of-sines, stepped-sine) and its parameters (multisine: period_s, f_min_hz, f_max_hz, lines (a grid name or {list: [harmonics]}), amplitude_exponent, phases, seed, amplitude_pp, cycles; sum-of-sines: frequencies_hz, amplitudes, phases_deg, duration_s; stepped-sine: frequencies_hz, periods, ramp_periods, amplitude_pp)."
          required: [kind]
          properties:
            kind: { type: string, enum: [multisine, sum-of-sines, stepped-sine] }
        unit: { $ref: "#/components/schemas/AngleUnit" }
        sample_rate_hz: { type: number, description: "Sample rate, in Hz." }
        samples: { type: integer, minimum: 1, description: "Length of each series." }
        period_s: { type: number, description: "Period, in s (multisine)." }
        fundamental_hz: { type: number, description: "1 / period, in Hz (multisine)." }
        cycle_samples: { type: integer, minimum: 4, description: "Samples in one period (multisine)." }
        cycles: { type: integer, minimum: 1, description: "Periods played (multisine)." }
        excited_frequencies_hz: { type: array, items: { type: number }, description: "The frequencies that carry the stimulus' power, in Hz, increasing." }
        lines:
          type: object
          description: "Multisine: its lines, x(t) = Σ a_i cos(2π k_i t / period_s + φ_i)."
          required: [harmonics, amplitudes, phases_rad, schroeder_crest_factor]
          properties:
            harmonics: { type: array, items: { type: integer, minimum: 1 }, description: "Harmonic numbers k_i of 1/period_s." }
            amplitudes: { type: array, items: { type: number }, description: "Zero-to-peak amplitudes a_i, in unit." }
            phases_rad: { type: array, items: { type: number }, description: "Phases φ_i, in rad." }
            schroeder_crest_factor: { type: number, description: "The crest factor with Schroeder's phases, for comparison." }
        steps:
          type: array
          description: "Stepped sine: each step in playing order."
          items:
            type: object
            required: [frequency_hz, start_s, duration_s, periods]
            properties:
              frequency_hz: { type: number, description: "Step frequency, in Hz." }
              start_s: { type: number, description: "Start of the step's first period, in s." }
              duration_s: { type: number, description: "periods / frequency_hz, in s." }
              periods: { type: integer, minimum: 1 }
        crest_factor: { type: number, description: "Peak |position| over RMS position (over one period for a multisine); √2 for one sine." }
        peak_velocity: { type: number, minimum: 0, description: "Largest |velocity| over the samples, in unit/s (the exact derivative, sampled)." }
        peak_acceleration: { type: number, minimum: 0, description: "Largest |acceleration| over the samples, in unit/s²." }
        platform:
          type: object
          description: "The platform limits the design was checked against (those given)."
          properties:
            max_velocity: { type: number, description: "In unit/s." }
            max_acceleration: { type: number, description: "In unit/s²." }
        time_s: { type: array, items: { type: number }, description: "Sample times, in s." }
        velocity: { type: array, items: { type: number }, description: "Velocity, in unit/s." }
        position: { type: array, items: { type: number }, description: "Position, in unit." }

    Subject:
      description: "Subject data: body mass and height (the model computes m, h, J from Winter's tables), or the pendulum parameters directly."
      oneOf:
        - type: object
          additionalProperties: false
          required: [mass_kg, height_m]
          properties:
            mass_kg: { type: number, minimum: 10, maximum: 300, description: "Whole-body mass, in kg. Outside 10–300 kg it is refused (422), with a hint when the value looks like another unit (cm, g)." }
            height_m: { type: number, minimum: 0.5, maximum: 2.5, description: "Standing height, in m. Outside 0.5–2.5 m it is refused (422), with a hint when the value looks like another unit (cm, g)." }
        - type: object
          additionalProperties: false
          required: [m_kg, h_m, J_kgm2]
          properties:
            m_kg: { type: number, minimum: 5, maximum: 300, description: "Body mass above the ankles, in kg. Outside 5–300 kg it is refused (422), with a hint when the value looks like another unit (cm, g)." }
            h_m: { type: number, minimum: 0.2, maximum: 1.5, description: "Centre-of-mass height above the ankle joint, in m. Outside 0.2–1.5 m it is refused (422), with a hint when the value looks like another unit (cm, g)." }
            J_kgm2: { type: number, minimum: 1, maximum: 500, description: "Moment of inertia about the ankle joint, in kg·m². Outside 1–500 kg·m² it is refused (422), with a hint when the value looks like another unit (cm, g)." }

    Recording:
      type: object
      description: |
        The canonical recording. Only sample_rate_hz, response, a
        stimulus (or a prts spec with stimulus_amplitude_pp) and a cycle
        length (cycle_samples or prts) are required. Cycle definition by
        precedence: cycle_starts; or start_sample + cycle_samples (or the PRTS
        period) + skip_cycles.
      additionalProperties: false
      required: [sample_rate_hz, response]
      properties:
        sample_rate_hz: { type: number, minimum: 0.001, maximum: 1000000, description: "Sample rate, in Hz (0.001 to 10⁶)." }
        stimulus: { type: array, items: { type: number, minimum: -1000000, maximum: 1000000 }, description: "Support-surface angle, in unit; magnitudes up to 10⁶ deg (17453.29 rad in rad). With stimulus_kind torque: the joint torque, in N·m (magnitudes up to 10⁵ N·m)." }
        response: { type: array, items: { type: number, minimum: -1000000, maximum: 1000000 }, minItems: 1, description: "Body-sway angle, in unit; magnitudes up to 10⁶ deg (17453.29 rad in rad)." }
        unit: { $ref: "#/components/schemas/AngleUnit" }
        stimulus_kind: { type: string, enum: [angle, torque], default: angle, description: "angle: the stimulus is a tilt in unit; torque: a joint torque in N·m (magnitudes up to 10⁵ N·m; stimulus_amplitude_pp in N·m too), never converted by unit, and the FRF is angle over torque in rad/(N·m), fitted with model impedance. Left out of documents when angle." }
        cycle_samples: { type: integer, minimum: 4, description: "Samples per stimulus cycle." }
        skip_cycles: { type: integer, minimum: 0, default: 1, description: "Leading cycles discarded as transient." }
        start_sample: { type: integer, minimum: 0, default: 0, description: "First sample of the first cycle." }
        cycle_starts: { type: array, items: { type: integer, minimum: 0 }, minItems: 1, description: "Explicit first samples of the analysed cycles, strictly increasing (a repeat or a smaller value is 422 naming cycle_starts[k]; overlapping windows are allowed)." }
        stimulus_lag_samples: { type: integer, default: 0, description: "Stimulus window k starts at response window k's start plus this many samples (may be negative)." }
        prts: { $ref: "#/components/schemas/PrtsSpec" }
        stimulus_design: { $ref: "#/components/schemas/StimulusDesign" }
        stimulus_amplitude_pp: { type: number, exclusiveMinimum: 0, maximum: 1000000, description: "Peak-to-peak amplitude of the ideal stimulus (of prts or stimulus_design) used when stimulus is omitted, in unit (at most 10⁶ deg)." }
        stimulus_visual: { type: array, items: { type: number, minimum: -1000000, maximum: 1000000 }, description: "A second stimulus in the same trial: the visual-scene angle, in unit, one value per sample, on lines disjoint from the support stimulus' (with stimulus_visual_design; an angle stimulus only). Each stimulus gets its FRF (Frf.frfs); model ic-dual fits both." }
        stimulus_visual_design: { $ref: "#/components/schemas/StimulusDesign" }
        subject: { $ref: "#/components/schemas/Subject" }
        condition: { type: string, maxLength: 256 }
        label: { type: string, maxLength: 256 }
        metadata: { type: object, description: "Free metadata, stored as given; at most 65536 bytes as compact JSON." }
        input: { $ref: "#/components/schemas/InputReport" }
        truth:
          type: object
          additionalProperties: false
          description: "Simulated recordings: what they were simulated with (not used by the analysis)."
          required: [model, parameters, subject, noise_torque_rms_nm, noise_sensor_rms, seed]
          properties:
            model: { type: string, description: "Model family (ic, ic-passive, ic-pid, ic-activation, ic-dual with a visual design; impedance has no time-domain loop and is a 422 naming model)." }
            parameters: { type: object, additionalProperties: { type: number }, description: "Every model parameter by id, in its SI unit (Kp N·m/rad, tau_d s, …)." }
            subject: { $ref: "#/components/schemas/Subject" }
            noise_torque_rms_nm: { type: number, description: "RMS of the pink torque noise, in N·m." }
            noise_sensor_rms: { type: number, description: "RMS of the pink sensor noise, in unit." }
            seed: { type: integer, minimum: 0 }

    StimulusDesign:
      type: object
      description: |
        A periodic stimulus design, by kind: prts (the PrtsSpec members; the same as the recording's prts field, which it may not accompany: 422 naming stimulus_design), multisine (a multisine spec as GET /v1/stimuli/multisine takes it: period_s, f_min_hz, f_max_hz, lines (a grid name all, odd, odd-odd, random-odd, or {list: [harmonics]}), amplitude_exponent, phases, seed) or lines (period_s and the excited harmonics, strictly increasing, below Nyquist; no ideal signal, so stimulus must be recorded). It gives the period (cycle_samples) and the lines the FRF is computed on; power on the other lines up to f_max_hz is nonexcited_power_pct. Errors name the member under the field (stimulus_design.f_max_hz).
      required: [kind]
      properties:
        kind: { type: string, enum: [prts, multisine, lines] }
        period_s: { type: number, exclusiveMinimum: 0, description: "multisine, lines: the period, in s (a whole number of samples)." }
        harmonics: { type: array, items: { type: integer, minimum: 1 }, minItems: 1, description: "lines: the excited harmonic numbers of 1/period_s." }
        f_min_hz: { type: number, minimum: 0, description: "multisine: lowest excited frequency, in Hz." }
        f_max_hz: { type: number, exclusiveMinimum: 0, description: "multisine: highest excited frequency, in Hz, below Nyquist." }
        lines: { description: "multisine: a grid name (all, odd, odd-odd, random-odd) or {list: [harmonics]}." }
        amplitude_exponent: { type: number, minimum: -4, maximum: 4, description: "multisine: line amplitudes ∝ f^−k." }
        phases: { type: string, enum: [schroeder, optimised, optimized] }
        seed: { type: integer, minimum: 0 }
        order: { type: integer, description: "prts: as PrtsSpec." }
        state_duration_s: { type: number, description: "prts: as PrtsSpec, in s." }
        feedback: { type: array, items: { type: integer } }
        start_state: { type: integer, minimum: 0 }
        invert: { type: boolean }

    InputReport:
      type: object
      description: What reading the file changed in its samples; kept with the recording and repeated in its FRF.
      additionalProperties: false
      properties:
        gaps_filled: { type: integer, minimum: 0, description: "Missing samples filled by linear interpolation (gaps=interpolate)." }
        resampled:
          type: object
          additionalProperties: false
          required: [method, rate_hz, original_samples, largest_original_step_s]
          properties:
            method: { type: string, enum: [linear], description: "Linear interpolation between the neighbouring time stamps." }
            rate_hz: { type: number, description: "The uniform rate resampled to, in Hz." }
            original_samples: { type: integer, description: "Samples in the file before resampling." }
            largest_original_step_s: { type: number, description: "Largest step between two time stamps of the file, in s." }
        alignment:
          type: object
          additionalProperties: false
          required: [start_sample, correlation_peak, second_peak_ratio]
          description: "What align=auto found: the first full PRTS cycle of the recorded stimulus, by cross-correlation with the ideal sequence."
          properties:
            start_sample: { type: integer, minimum: 0, description: "The first full cycle's first sample (set as the recording's start_sample)." }
            correlation_peak: { type: number, description: "Normalised cross-correlation at the peak (1: identical shape; at least 0.5 accepted)." }
            second_peak_ratio: { type: number, description: "The highest peak more than one PRTS state away, relative to the peak (at most 0.6 accepted)." }

    RecordingSummary:
      type: object
      required: [id, created_at, summary]
      properties:
        id: { type: string, format: uuid }
        created_at: { type: string, format: date-time, description: "UTC, millisecond precision." }
        label: { type: [string, "null"] }
        condition: { type: [string, "null"] }
        created_by_token: { type: string, description: "Id of the access token that stored it (never its secret); present when the server ran with --auth tokens." }
        summary:
          type: object
          required: [samples, sample_rate_hz, duration_s, unit, cycle_samples, cycles_found, cycles_skipped, cycles_analysed, ignored_trailing_samples]
          properties:
            samples: { type: integer, description: "Samples per series." }
            sample_rate_hz: { type: number, description: "In Hz." }
            duration_s: { type: number, description: "Length of the recording, in s." }
            unit: { $ref: "#/components/schemas/AngleUnit" }
            cycle_samples: { type: integer, description: "Samples per cycle." }
            cycles_found: { type: integer, description: "Complete cycles in the recording (analysed + skipped)." }
            cycles_skipped: { type: integer, description: "Leading cycles discarded as transient." }
            cycles_analysed: { type: integer, minimum: 1 }
            ignored_trailing_samples: { type: integer, description: "Samples after the last complete cycle." }
            fundamental_hz: { type: number, description: "1 / cycle duration, in Hz." }
            stimulus_even_harmonic_power_pct: { type: number, description: "Share of the stimulus power on even harmonics, in % (odd-harmonic check: at most 1 %), over the harmonics up to f_max_hz (2.05 Hz by default), out of the even ones and the odd ones where the ideal PRTS has power." }
            even_harmonic_power_pct: { type: number, description: "Share of the response power on even harmonics, in % (nonlinearity check)." }

    RecordingList:
      type: object
      required: [items, total, limit, offset]
      properties:
        items: { type: array, items: { $ref: "#/components/schemas/RecordingSummary" } }
        total: { type: integer, description: "Matching recordings over all pages." }
        limit: { type: integer }
        offset: { type: integer }

    StoredRecording:
      allOf:
        - { $ref: "#/components/schemas/RecordingSummary" }
        - type: object
          required: [recording]
          properties:
            recording: { $ref: "#/components/schemas/Recording" }

    Band:
      type: [array, "null"]
      items: { type: number }
      minItems: 2
      maxItems: 2

    FrfPoint:
      type: object
      required: [f_hz, re, im, gain, phase_deg, coherence, gain_ci95, phase_ci95_deg]
      properties:
        f_hz: { type: number, description: "Frequency, in Hz (mean of the member harmonics)." }
        re: { type: number, description: "Re H (unitless)." }
        im: { type: number, description: "Im H (unitless)." }
        gain: { type: number, minimum: 0, description: "|H| (unitless)." }
        phase_deg: { type: number, description: "arg H, in degrees, unwrapped from the lowest frequency." }
        coherence: { type: number, minimum: 0, maximum: 1, description: "γ² (unitless)." }
        gain_ci95: { $ref: "#/components/schemas/Band", description: "Peterka's 95 % band of the gain [lo, hi] (unitless); null when ν ≤ 2." }
        phase_ci95_deg: { $ref: "#/components/schemas/Band", description: "95 % band of the phase [lo, hi], in degrees; null when ν ≤ 2." }
        harmonics: { type: array, items: { type: integer }, description: "Harmonic numbers averaged into this point." }
        stimulus_psd: { type: number, description: "Φ_SS,SS, in power_unit/Hz." }
        response_psd: { type: number, description: "Φ_BS,BS, in power_unit/Hz." }

    Frf:
      type: object
      required: [frequencies, cycles_analysed, even_harmonic_power_pct, nonexcited_power_pct, periodic_power, remnant_power, binning, warnings]
      properties:
        frequencies: { type: array, items: { $ref: "#/components/schemas/FrfPoint" } }
        cycles_analysed: { type: integer, minimum: 1 }
        even_harmonic_power_pct: { type: number, description: "Share of response power on even harmonics, in %." }
        periodic_power: { type: number, description: "Variance of the cycle-averaged response, in power_unit." }
        remnant_power: { type: number, description: "Mean squared deviation of the cycles from their average, in power_unit." }
        binning: { type: string, enum: [none, peterka, log] }
        points_per_decade: { type: number }
        power_unit: { type: string, description: "The recording's angle unit squared: deg^2 or rad^2 (rad^2 over a torque stimulus, whose own PSD is in (N·m)^2/Hz)." }
        stimulus_kind: { type: string, enum: [torque], description: "Present only over a torque stimulus (N·m)." }
        unit: { type: string, enum: ["rad/(N·m)"], description: "Unit of H, present only over a torque stimulus; over an angle H is unitless." }
        sample_rate_hz: { type: number, description: "In Hz." }
        cycle_samples: { type: integer }
        fundamental_hz: { type: number, description: "In Hz." }
        f_max_hz: { type: number, description: "Highest harmonic analysed, in Hz." }
        stimulus_even_harmonic_power_pct: { type: number, description: "The odd-harmonic check, in %: share of the stimulus power on even harmonics, over the harmonics up to f_max_hz (2.05 Hz by default), out of the even ones and the odd ones where the ideal PRTS has power (at most 1 %). For a multisine or lines stimulus_design: the share of the stimulus power on the lines its design does not excite (at most 1 %)." }
        frfs:
          type: object
          description: "Only for a recording with two stimuli (stimulus_visual): each stimulus' FRF on its own lines, with its coherence, bands and checks (support: the support-surface stimulus, the same as this document's own points; visual: the visual-scene stimulus). Each nonexcited_power_pct leaves the other stimulus' lines out."
          required: [support, visual]
          properties:
            support: { $ref: "#/components/schemas/Frf" }
            visual: { $ref: "#/components/schemas/Frf" }
        cycles: { type: object, description: "The analysed windows (sample indices) and how they were found." }
        nonexcited_power_pct: { type: number, description: "Share of the response power on the harmonics up to f_max_hz that the stimulus does not excite, in % (for a PRTS the even ones, and any odd one without stimulus power; for a designed stimulus the lines off its design): nonlinear distortion, non-stationarity or a wrong period; the high_nonexcited_power check." }
        detrend: { type: string, enum: [none, mean, linear], description: "What was taken out of the response." }
        detrend_slope_per_s: { type: [number, "null"], description: "Slope removed by detrend=linear, in the recording's unit per second; null otherwise." }
        warnings: { type: array, items: { $ref: "#/components/schemas/Warning" }, description: "Quality checks of the recording and its spectra." }

        input: { $ref: "#/components/schemas/InputReport" }
    Warning:
      type: object
      description: |
        One finding of a quality check. severity warning: the result should not be used as it is (`swayid fit --strict` exits 3); info: worth knowing, common on good trials.

        | code | severity | value | threshold |
        | --- | --- | --- | --- |
        | one_cycle | warning | cycles analysed | 2 |
        | low_coherence | warning | median γ² of the FRF points up to 2.05 Hz | 0.5 |
        | high_nonexcited_power | warning | nonexcited_power_pct (%) | 25 |
        | drift | warning (info once detrend=linear removed it) | linear-trend share of the analysed response power (%) | 10 |
        | stimulus_not_ideal | warning | % of the measured cycle-averaged stimulus power the best-scaled ideal PRTS leaves unexplained | 10 |
        | overlapping_windows | warning | smallest gap between cycle_starts (samples) | cycle_samples |
        | band_above_nyquist | warning | f_max_hz or band_hz upper end (Hz) | Nyquist (Hz) |
        | parameter_at_bound | warning | the estimate (its unit) | the bound it lies on |
        | poorly_identified | warning (info for tau_f, Kf) | rel_sem_residual | 1 |
        | low_vaf | warning | vaf_pct (%) | 50 |
        | unstable_optimum | warning | — | — |
      required: [code, severity, message, value, threshold]
      additionalProperties: false
      properties:
        code: { type: string, enum: [one_cycle, low_coherence, high_nonexcited_power, drift, stimulus_not_ideal, parameter_at_bound, poorly_identified, unstable_optimum, low_vaf, overlapping_windows, band_above_nyquist] }
        severity: { type: string, enum: [info, warning] }
        message: { type: string }
        value: { type: [number, "null"], description: "The measured quantity (unit in the table above)." }
        threshold: { type: [number, "null"], description: "The limit it was compared with." }

    ParameterBounds:
      type: object
      additionalProperties: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }

    FitRequest:
      type: object
      description: "Everything optional. Parameter maps are keyed by identifier (Wp, Kp, Kd, tau_d, tau_f, Kf; ic-passive adds Kpas, Bpas; ic-pid Ki; ic-activation tau_a; impedance has I, B, K, tau_d) with values in the parameter's unit (Kp N·m/rad, Kd N·m·s/rad, tau_d s, tau_f s, Kf rad/(N·m), Wp unitless, Kpas N·m/rad, Bpas N·m·s/rad, Ki N·m/(rad·s), tau_a s, I kg·m², B N·m·s/rad, K N·m/rad). A model predicting two FRFs (ic-dual) is a 422 naming model; a model for the other stimulus kind than the recording's is a 422 naming model."
      additionalProperties: false
      properties:
        model: { type: string, default: ic, description: "Model family (see GET /v1/models)." }
        subject: { $ref: "#/components/schemas/Subject" }
        fixed: { type: object, additionalProperties: { type: number }, description: "Parameters held at a value, in the parameter's unit; finite, within the bounds in effect, and never ≤ 0 for a delay or time constant or < 0 for a gain." }
        bounds: { $ref: "#/components/schemas/ParameterBounds" }
        initial: { type: object, additionalProperties: { type: number }, description: "Initial values of the first start." }
        band_hz: { type: array, items: { type: number }, minItems: 2, maxItems: 2, default: [0, 2.05], description: "Inclusive frequency band of the fit, in Hz; the default starts at the lowest excited harmonic. A recording's FRF points are chosen by harmonic index: harmonics ⌈low/f0⌉ … ⌊high/f0⌋ of the fundamental f0 (a binned point by its mean harmonic)." }
        starts: { type: integer, minimum: 1, maximum: 1000, default: 12, description: "Multi-start count (1–1000): literature defaults + a Halton design over the bounds, generated as the starts run." }
        allow_unstable: { type: boolean, default: false, description: "Report the best optimum even when its closed loop is unstable (with its VAF); by default the best stable optimum among the starts is reported." }
        max_iterations: { type: integer, minimum: 1, maximum: 10000, default: 200, description: "Iteration limit of each start (1–10 000)." }
        binning: { type: string, enum: [none, peterka, log], default: none, description: "FRF binning the fit uses." }
        points_per_decade: { type: number, minimum: 1, maximum: 1000, default: 10, description: "With binning=log (alone it selects log)." }
        f_max_hz: { type: number, exclusiveMinimum: 0, description: "Highest FRF frequency, in Hz." }
        detrend: { type: string, enum: [none, mean, linear], default: mean, description: "What is taken out of the response before its spectra (see GET /v1/recordings/{id}/frf)." }
        bootstrap: { type: integer, minimum: 1, maximum: 2000, description: "Cycle bootstrap (not in the seed paper): this many resamples (200 is usual, at most 2000) of the analysed cycles, drawn with replacement; each resample's FRF is refitted from the optimum (one start), and the report gains ci95_bootstrap (percentile 95 % intervals), ci95_bootstrap_basic (basic 95 % intervals), ci95_bootstrap_expanded (the basic ones widened for the few cycles resampled), bootstrap_bias and bootstrap. Deterministic for a bootstrap_seed. Needs at least 2 analysed cycles (else a 422 naming bootstrap). Left out: no bootstrap, and the report is as without it." }
        bootstrap_seed: { type: integer, minimum: 0, maximum: 18446744073709551615, default: 0, description: "Seed of the bootstrap's draws (resample i draws from stream i of a ChaCha8 generator with this seed); only with bootstrap." }
      dependentRequired:
        bootstrap_seed: [bootstrap]

    GroupFitRequest:
      description: "A FitRequest without the FRF options (binning, points_per_decade, f_max_hz, detrend), which are the group's, and without bootstrap (a mean FRF, or FRF points, have no cycles to resample: a 422 naming bootstrap)."
      allOf:
        - { $ref: "#/components/schemas/FitRequest" }
        - not:
            anyOf:
              - { required: [binning] }
              - { required: [points_per_decade] }
              - { required: [f_max_hz] }
              - { required: [detrend] }
              - { required: [bootstrap] }
              - { required: [bootstrap_seed] }

    GroupRequest:
      type: object
      additionalProperties: false
      required: [recording_ids, label]
      properties:
        recording_ids: { type: array, items: { type: string }, minItems: 1, maxItems: 1000, description: "Member recordings (ids from POST /v1/recordings), each once; the order is kept." }
        label: { type: string, maxLength: 256, description: "Name of the group (e.g. the condition)." }
        binning: { type: string, enum: [none, peterka, log], default: none, description: "FRF binning of every member." }
        points_per_decade: { type: number, minimum: 1, maximum: 1000, description: "With binning=log." }
        f_max_hz: { type: number, exclusiveMinimum: 0, description: "Highest FRF frequency of every member, in Hz." }
        detrend: { type: string, enum: [none, mean, linear], default: mean, description: "What is taken out of every member's response." }

    GroupPoint:
      description: "One frequency of the averaged FRF: H is the complex mean of the members' H (re, im, and its gain and unwrapped phase), coherence the mean γ², the PSDs the mean PSDs; the 95 % bands are null (see the SDs)."
      allOf:
        - { $ref: "#/components/schemas/FrfPoint" }
        - type: object
          required: [gain_sd, phase_sd_deg, coherence_sd]
          properties:
            gain_sd: { type: [number, "null"], description: "Sample SD of the members' gains (unitless); null for one member." }
            phase_sd_deg: { type: [number, "null"], description: "Sample SD of the members' phases about the mean phase, in degrees; null for one member." }
            coherence_sd: { type: [number, "null"], description: "Sample SD of the members' coherences (unitless); null for one member." }

    Group:
      type: object
      required: [id, created_at, label, members, frequencies, even_harmonic_power_pct, request]
      properties:
        id: { type: string, format: uuid }
        created_at: { type: string, format: date-time }
        label: { type: string }
        members: { type: array, items: { type: string }, description: "The member recording ids, in the order given." }
        frequencies: { type: array, items: { $ref: "#/components/schemas/GroupPoint" } }
        even_harmonic_power_pct: { type: number, description: "Mean of the members' even-harmonic response power shares, in %." }
        request: { $ref: "#/components/schemas/GroupRequest" }
        created_by_token: { type: string, description: "Id of the access token that stored it (never its secret); present when the server ran with --auth tokens." }

    FitParameter:
      type: object
      required: [value, sem, rel_sem, unit, at_bound, fixed]
      properties:
        value: { type: number, description: "Estimate, in unit." }
        sem: { type: [number, "null"], description: "Standard error of the mean (eq. 7), in unit; null when JᵀJ is singular (see sem_note)." }
        rel_sem: { type: [number, "null"], description: "sem / |value| (unitless); null when sem is null or the value is 0." }
        unit: { type: string, description: "The parameter's unit." }
        at_bound: { type: boolean }
        fixed: { type: boolean }
        lower: { type: number, description: "Lower bound used, in unit." }
        upper: { type: number, description: "Upper bound used, in unit." }

    FitReport:
      type: object
      description: "The canonical fit. VAF = (1 − Σ(BS_exp − BS_est)² / Σ BS_est²) · 100 % over the cycle-averaged sway (eq. 6)."
      required: [model, parameters, correlation, cost, stable, vaf_pct, vaf_measured_pct, starts, iterations, evaluations, termination, frf_model, warnings]
      properties:
        model: { type: string }
        subject:
          type: object
          properties:
            m_kg: { type: number, description: "In kg." }
            h_m: { type: number, description: "In m." }
            J_kgm2: { type: number, description: "In kg·m²." }
        parameters: { type: object, additionalProperties: { $ref: "#/components/schemas/FitParameter" } }
        correlation:
          type: [object, "null"]
          properties:
            parameters: { type: array, items: { type: string } }
            matrix: { type: array, items: { type: array, items: { type: number } } }
        sem_note: { type: [string, "null"] }
        cost: { type: number, description: "E of eq. 5 (unitless)." }
        stable: { type: boolean, description: "The closed loop at the reported parameters is asymptotically stable (no characteristic root with Re s ≥ 0). False only when no start reached a stable optimum, or with allow_unstable." }
        stability_note: { type: [string, "null"], description: "Why the loop is not stable, when it is not." }
        vaf_pct: { type: [number, "null"], description: "Variance accounted for (eq. 6: denominator the model's sway Σ BS_est²), in %. Null without time series or at an unstable optimum (see vaf_note)." }
        vaf_measured_pct: { type: [number, "null"], description: "VAF with the measured sway's variance Σ BS_exp² as the denominator, in %. Null as vaf_pct, or when the measured sway has no variance." }
        vaf_note: { type: [string, "null"], description: "Why vaf_pct or vaf_measured_pct is null, if one is." }
        band_hz: { type: array, items: { type: number }, description: "In Hz." }
        frequencies_used: { type: integer }
        starts: { type: integer }
        best_start: { type: integer }
        iterations: { type: integer }
        evaluations: { type: integer }
        jacobian_evaluations: { type: integer }
        termination: { type: string }
        frf_model:
          type: array
          items:
            type: object
            required: [f_hz, re, im]
            properties:
              f_hz: { type: number, description: "In Hz." }
              re: { type: number, description: "Re H of the fitted model (unitless)." }
              im: { type: number, description: "Im H (unitless)." }
        warnings: { type: array, items: { $ref: "#/components/schemas/Warning" }, description: "Quality checks: those of the FRF the fit used, then the fit's own." }
        ci95_bootstrap:
          type: object
          description: "Only with bootstrap in the request: per free parameter (in model order), the percentile 95 % interval [2.5 %, 97.5 %] of the resamples' estimates (linear interpolation between order statistics), in the parameter's unit; null when no resample's refit succeeded. Not in the seed paper (sem stays eq. 7); its coverage is in docs/sem-calibration.md."
          additionalProperties:
            type: [array, "null"]
            items: { type: number }
            minItems: 2
            maxItems: 2
        ci95_bootstrap_basic:
          type: object
          description: "Only with bootstrap in the request: per free parameter (in model order), the basic (reverse-percentile) 95 % interval [2θ̂ − q97.5, 2θ̂ − q2.5] from the same resamples (Davison & Hinkley 1997, eq. 5.6; θ̂ the reported value, q the percentiles of ci95_bootstrap), in the parameter's unit; null when no resample's refit succeeded. It takes off a bias the refits repeat where the percentile interval doubles it; its coverage is in docs/sem-calibration.md."
          additionalProperties:
            type: [array, "null"]
            items: { type: number }
            minItems: 2
            maxItems: 2
        ci95_bootstrap_expanded:
          type: object
          description: "Only with bootstrap in the request: per free parameter (in model order), ci95_bootstrap_basic widened for the few cycles resampled: each end's distance from the reported value times sqrt(m/(m − 1))·t_{m−1}(0.975)/z(0.975) for m analysed cycles (1.584 for 5; the plug-in variance of m resampled units, Davison & Hinkley 1997 §5.2, and Student's t of m − 1 degrees of freedom, as Hesterberg 2015's expanded percentile interval), in the parameter's unit; null when no resample's refit succeeded. On 2-minute prts-80 trials it covers Wp, Kp, Kd and τD 88–96 % of the time (docs/sem-calibration.md), where the percentile and basic intervals cover 69.5–92 %."
          additionalProperties:
            type: [array, "null"]
            items: { type: number }
            minItems: 2
            maxItems: 2
        bootstrap_bias:
          type: object
          description: "Only with bootstrap in the request: per free parameter (in model order), the bootstrap's bias estimate, the mean of the resamples' estimates minus the reported value (Efron & Tibshirani 1993, eq. 10.2), in the parameter's unit; null when no resample's refit succeeded."
          additionalProperties:
            type: [number, "null"]
        bootstrap:
          type: object
          description: "Only with bootstrap in the request."
          required: [resamples, seed, failed]
          properties:
            resamples: { type: integer, minimum: 1, description: "Resamples drawn." }
            seed: { type: integer, minimum: 0, description: "Seed of the draws." }
            failed: { type: integer, minimum: 0, description: "Resamples whose refit failed, or ended at an unstable loop when the fit keeps to stable optima; the intervals come from the others." }
        outputs:
          type: array
          description: "Only for a fit of two FRFs at once (a recording with stimulus_visual, fitted with model ic-dual): per model output (surface, visual), its points used, its share of the cost and its fitted FRF. The VAF is not computed for such a fit (vaf_note says why)."
          items:
            type: object
            additionalProperties: false
            required: [id, unit, frequencies_used, cost, frf_model]
            properties:
              id: { type: string, enum: [surface, visual] }
              unit: { type: string }
              frequencies_used: { type: integer, minimum: 0 }
              cost: { type: number, description: "This output's part of the cost E (eq. 5)." }
              frf_model: { $ref: "#/components/schemas/FitReport/properties/frf_model" }

    StoredFit:
      allOf:
        - { $ref: "#/components/schemas/FitReport" }
        - type: object
          required: [id, created_at, swayid_version, request]
          oneOf:
            - { required: [recording_id], not: { anyOf: [{ required: [group_id] }, { required: [frf_id] }] } }
            - { required: [group_id], not: { anyOf: [{ required: [recording_id] }, { required: [frf_id] }] } }
            - { required: [frf_id], not: { anyOf: [{ required: [recording_id] }, { required: [group_id] }] } }
          properties:
            id: { type: string, format: uuid }
            recording_id: { type: string, format: uuid, description: "The recording fitted (fits of recordings)." }
            group_id: { type: string, format: uuid, description: "The group whose averaged FRF was fitted (fits of groups)." }
            frf_id: { type: string, format: uuid, description: "The FRF points fitted (fits of POST /v1/frfs/{id}/fits)." }
            created_at: { type: string, format: date-time }
            swayid_version: { type: string, description: "Version of swayid that computed the fit." }
            created_by_token: { type: string, description: "Id of the access token that stored it (never its secret); present when the server ran with --auth tokens." }
            request: { $ref: "#/components/schemas/FitRequest" }

    FrfPointsDocument:
      type: object
      additionalProperties: false
      required: [points]
      description: "FRF points fitted directly. Each point gives H as re and im, or as gain and phase_deg (not both); coherence is γ², 1 when absent. Frequencies increase from point to point."
      properties:
        points:
          type: array
          minItems: 1
          maxItems: 20000
          items:
            type: object
            additionalProperties: false
            required: [f_hz]
            properties:
              f_hz: { type: number, exclusiveMinimum: 0, maximum: 500000, description: "Frequency, in Hz." }
              re: { type: number, minimum: -1000000, maximum: 1000000, description: "Re H (unitless), with im; 10⁻⁶ ≤ |H| ≤ 10⁶." }
              im: { type: number, minimum: -1000000, maximum: 1000000, description: "Im H (unitless), with re." }
              gain: { type: number, minimum: 0.000001, maximum: 1000000, description: "|H| (unitless), with phase_deg." }
              phase_deg: { type: number, minimum: -1000000, maximum: 1000000, description: "arg H, in degrees, with gain." }
              coherence: { type: number, minimum: 0, maximum: 1, description: "γ² (unitless); 1 when absent." }
        subject: { $ref: "#/components/schemas/Subject" }
        label: { type: string, maxLength: 256 }

    FrfPointsSummary:
      type: object
      required: [id, created_at, label, summary]
      properties:
        id: { type: string, format: uuid }
        created_at: { type: string, format: date-time }
        label: { type: [string, "null"] }
        summary:
          type: object
          required: [points, f_min_hz, f_max_hz, coherence_given, warnings]
          properties:
            points: { type: integer, minimum: 1, description: "Number of points." }
            f_min_hz: { type: number, description: "Lowest frequency, in Hz." }
            f_max_hz: { type: number, description: "Highest frequency, in Hz." }
            coherence_given: { type: boolean, description: "Whether any point gives its coherence (else every γ² is 1)." }
            warnings: { type: array, items: { $ref: "#/components/schemas/Warning" }, description: "Quality checks of the points (low_coherence)." }

    StoredFrfPoints:
      allOf:
        - { $ref: "#/components/schemas/FrfPointsSummary" }
        - type: object
          required: [frf]
          properties:
            frf: { $ref: "#/components/schemas/FrfPointsDocument" }

    FitList:
      type: object
      required: [items]
      properties:
        items: { type: array, items: { $ref: "#/components/schemas/StoredFit" } }

    JointFitRequest:
      type: object
      description: "A FitRequest (model, subject, fit options, and the FRF options of the recording members) with the members and the sharing spec. At most 16 members."
      additionalProperties: false
      required: [members]
      properties:
        members:
          type: array
          minItems: 1
          maxItems: 16
          items:
            type: object
            additionalProperties: false
            required: [condition]
            oneOf:
              - { required: [recording_id], not: { required: [group_id] } }
              - { required: [group_id], not: { required: [recording_id] } }
            properties:
              condition: { type: string, minLength: 1, maxLength: 256, description: "The condition's name, unique within the request." }
              recording_id: { type: string, description: "A stored recording (POST /v1/recordings)." }
              group_id: { type: string, description: "A stored group (POST /v1/groups)." }
        per_condition: { type: array, items: { type: string }, description: "Parameters estimated per condition, the rest shared; default the model's sensory weight (Wp); [] shares every parameter. A fixed parameter cannot be per condition." }
        model: { $ref: "#/components/schemas/FitRequest/properties/model" }
        subject: { $ref: "#/components/schemas/Subject" }
        fixed: { $ref: "#/components/schemas/FitRequest/properties/fixed" }
        bounds: { $ref: "#/components/schemas/ParameterBounds" }
        initial: { $ref: "#/components/schemas/FitRequest/properties/initial" }
        band_hz: { $ref: "#/components/schemas/FitRequest/properties/band_hz" }
        starts: { $ref: "#/components/schemas/FitRequest/properties/starts" }
        allow_unstable: { $ref: "#/components/schemas/FitRequest/properties/allow_unstable" }
        max_iterations: { $ref: "#/components/schemas/FitRequest/properties/max_iterations" }
        binning: { $ref: "#/components/schemas/FitRequest/properties/binning" }
        points_per_decade: { $ref: "#/components/schemas/FitRequest/properties/points_per_decade" }
        f_max_hz: { $ref: "#/components/schemas/FitRequest/properties/f_max_hz" }
        detrend: { $ref: "#/components/schemas/FitRequest/properties/detrend" }

    FrfStatsMember:
      type: object
      description: "One stored source: a recording, FRF points, or a group (standing for each of its member recordings)."
      additionalProperties: false
      oneOf:
        - { required: [recording_id], not: { anyOf: [{ required: [frf_id] }, { required: [group_id] }] } }
        - { required: [frf_id], not: { anyOf: [{ required: [recording_id] }, { required: [group_id] }] } }
        - { required: [group_id], not: { anyOf: [{ required: [recording_id] }, { required: [frf_id] }] } }
      properties:
        recording_id: { type: string, description: "A stored recording (POST /v1/recordings); its FRF is computed with the request's FRF options." }
        frf_id: { type: string, description: "Stored FRF points (POST /v1/frfs), taken as given." }
        group_id: { type: string, description: "A stored group (POST /v1/groups): each member recording's FRF, with the group's FRF options." }

    FrfComparisonRequest:
      type: object
      description: "Two sets of at least two FRFs each after groups are expanded, at most 1000 each; relabellings × FRFs × frequencies at most 10⁹."
      additionalProperties: false
      required: [a, b]
      properties:
        a: { type: array, minItems: 1, maxItems: 1000, items: { $ref: "#/components/schemas/FrfStatsMember" }, description: "The first set." }
        b: { type: array, minItems: 1, maxItems: 1000, items: { $ref: "#/components/schemas/FrfStatsMember" }, description: "The second set, on the same frequency grid." }
        permutations: { type: integer, minimum: 1, maximum: 100000, default: 10000, description: "Random relabellings of the subjects; when the sets have no more distinct splits, every split is enumerated and p is exact." }
        seed: { type: integer, minimum: 0, default: 1, description: "Seed of the relabellings (ChaCha8)." }
        alpha: { type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.05, description: "Significance level of reject." }
        binning: { $ref: "#/components/schemas/FitRequest/properties/binning" }
        points_per_decade: { $ref: "#/components/schemas/FitRequest/properties/points_per_decade" }
        f_max_hz: { $ref: "#/components/schemas/FitRequest/properties/f_max_hz" }
        detrend: { $ref: "#/components/schemas/FitRequest/properties/detrend" }

    FrfDistanceRequest:
      type: object
      description: "One FRF and a reference group of at least three FRFs after groups are expanded (at most 1000)."
      additionalProperties: false
      required: [frf, reference]
      properties:
        frf:
          type: object
          description: "The FRF measured: one recording or one FRF points document."
          additionalProperties: false
          oneOf:
            - { required: [recording_id], not: { required: [frf_id] } }
            - { required: [frf_id], not: { required: [recording_id] } }
          properties:
            recording_id: { $ref: "#/components/schemas/FrfStatsMember/properties/recording_id" }
            frf_id: { $ref: "#/components/schemas/FrfStatsMember/properties/frf_id" }
        reference: { type: array, minItems: 1, maxItems: 1000, items: { $ref: "#/components/schemas/FrfStatsMember" }, description: "The reference group, on the FRF's frequency grid." }
        binning: { $ref: "#/components/schemas/FitRequest/properties/binning" }
        points_per_decade: { $ref: "#/components/schemas/FitRequest/properties/points_per_decade" }
        f_max_hz: { $ref: "#/components/schemas/FitRequest/properties/f_max_hz" }
        detrend: { $ref: "#/components/schemas/FitRequest/properties/detrend" }

    FrfComparison:
      type: object
      description: "The permutation test, as swayid compare-frfs prints it."
      additionalProperties: false
      required: [a, b, permutations, exact, seed, alpha, band, frequencies]
      properties:
        a: { type: array, items: { type: string }, description: "The first set's FRFs by name (recording or FRF points id; a group's member recordings)." }
        b: { type: array, items: { type: string }, description: "The second set's FRFs by name." }
        permutations: { type: integer, description: "Relabellings the p-values come from (all distinct splits when exact)." }
        exact: { type: boolean, description: "Whether every split was enumerated." }
        seed: { type: integer, minimum: 0 }
        alpha: { type: number }
        band:
          type: object
          additionalProperties: false
          required: [omnibus, level, reject]
          description: "The band test: two statistics on the same relabellings, each p-value exact under exchangeability; the sets differ when either Holm-adjusted p (over the two) is ≤ alpha."
          properties:
            omnibus:
              $ref: "#/components/schemas/FrfBandStatistic"
              description: "Σ over frequencies of the squared t (unitless): any difference in shape."
            level:
              $ref: "#/components/schemas/FrfBandStatistic"
              description: "The squared t of each subject's band-mean log H (unitless): a shift of the whole FRF, as a sensory-weight change makes (eq. 3: Wp scales H at every frequency)."
            reject: { type: boolean, description: "Either statistic's p_holm ≤ alpha." }
        frequencies:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [f_hz, gain_ratio, phase_difference_deg, statistic, p_value, p_holm, q_bh, reject]
            properties:
              f_hz: { type: number, description: "Frequency, in Hz." }
              gain_ratio: { type: number, description: "Geometric-mean gain of a over that of b (unitless)." }
              phase_difference_deg: { type: number, description: "Mean phase of a minus that of b, in degrees." }
              statistic: { type: number, description: "Squared two-sample t of the mean log H (unitless)." }
              p_value: { type: number, minimum: 0, maximum: 1, description: "Unadjusted." }
              p_holm: { type: number, minimum: 0, maximum: 1, description: "Holm-adjusted (family-wise error rate)." }
              q_bh: { type: number, minimum: 0, maximum: 1, description: "Benjamini–Hochberg q-value (false discovery rate), for exploration." }
              reject: { type: boolean, description: "p_holm ≤ alpha." }

    FrfBandStatistic:
      type: object
      additionalProperties: false
      required: [statistic, p_value, p_holm]
      properties:
        statistic: { type: number, description: "Unitless." }
        p_value: { type: number, minimum: 0, maximum: 1, description: "Unadjusted." }
        p_holm: { type: number, minimum: 0, maximum: 1, description: "Holm-adjusted over the two band statistics." }

    FrfDistance:
      type: object
      description: "The Mahalanobis distance, as swayid frf-distance prints it."
      additionalProperties: false
      required: [frf, reference, distance, frequencies]
      properties:
        frf: { type: string, description: "The FRF measured, by name." }
        reference: { type: array, items: { type: string }, description: "The reference group's FRFs by name." }
        distance: { type: number, minimum: 0, description: "Root mean square over frequencies of the per-frequency distance (unitless; about √2 for a member of the reference population)." }
        frequencies:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [f_hz, distance, gain_ratio, phase_difference_deg]
            properties:
              f_hz: { type: number, description: "Frequency, in Hz." }
              distance: { type: number, minimum: 0, description: "Mahalanobis distance of (log gain, phase), in units of the reference's spread." }
              gain_ratio: { type: number, description: "The FRF's gain over the reference's geometric-mean gain (unitless)." }
              phase_difference_deg: { type: number, description: "The FRF's phase minus the reference's mean phase, in degrees." }

    ConditionFit:
      type: object
      required: [condition, cost, band_hz, frequencies_used, stable, stability_note, vaf_pct, vaf_measured_pct, vaf_note, frf_model, warnings]
      properties:
        condition: { type: string }
        cost: { type: number, description: "E of eq. 5 over this condition's frequencies alone (unitless)." }
        band_hz: { type: array, items: { type: number }, description: "In Hz." }
        frequencies_used: { type: integer }
        stable: { type: boolean, description: "The closed loop with this condition's parameters is asymptotically stable." }
        stability_note: { type: [string, "null"] }
        vaf_pct: { type: [number, "null"], description: "Eq. 6 against this condition's cycle-averaged series, in %; null for an unstable loop (see vaf_note)." }
        vaf_measured_pct: { type: [number, "null"], description: "VAF over the measured sway's variance, in %." }
        vaf_note: { type: [string, "null"] }
        frf_model: { $ref: "#/components/schemas/FitReport/properties/frf_model" }
        warnings: { type: array, items: { $ref: "#/components/schemas/Warning" }, description: "The checks a single fit of this condition carries: its FRF's, then the fit's." }

    JointFitReport:
      type: object
      required: [model, subject, conditions, per_condition_parameters, parameters, per_condition, correlation, cost, stable, frequencies_used, starts, best_start, iterations, evaluations, jacobian_evaluations, termination, condition_fits]
      properties:
        model: { type: string }
        subject: { $ref: "#/components/schemas/FitReport/properties/subject" }
        conditions: { type: array, items: { type: string }, description: "The condition names, in the order of the members." }
        per_condition_parameters: { type: array, items: { type: string }, description: "The parameters estimated per condition." }
        parameters: { type: object, additionalProperties: { $ref: "#/components/schemas/FitParameter" }, description: "The shared and fixed parameters, each with its unit and SEMs." }
        per_condition:
          type: object
          description: "Per condition, its own estimate of each per-condition parameter: per_condition.{condition}.{parameter}."
          additionalProperties: { type: object, additionalProperties: { $ref: "#/components/schemas/FitParameter" } }
        correlation:
          type: [object, "null"]
          description: "Correlation of the estimated parameters; per-condition ones named per_condition.{condition}.{parameter}."
          properties:
            parameters: { type: array, items: { type: string } }
            matrix: { type: array, items: { type: array, items: { type: number } } }
        sem_note: { type: [string, "null"] }
        sem_residual_note: { type: [string, "null"] }
        cost: { type: number, description: "E of eq. 5 over the stacked residuals of every condition: εᵀε/N with N all conditions' frequencies (unitless)." }
        stable: { type: boolean, description: "Every condition's closed loop is stable." }
        frequencies_used: { type: integer, description: "Summed over the conditions." }
        starts: { type: integer }
        best_start: { type: integer }
        iterations: { type: integer }
        evaluations: { type: integer }
        jacobian_evaluations: { type: integer }
        termination: { type: string }
        condition_fits: { type: array, items: { $ref: "#/components/schemas/ConditionFit" } }

    StoredJointFit:
      allOf:
        - { $ref: "#/components/schemas/JointFitReport" }
        - type: object
          required: [id, created_at, swayid_version, request, members]
          properties:
            id: { type: string, format: uuid }
            created_at: { type: string, format: date-time }
            swayid_version: { type: string, description: "Version of swayid that computed the joint fit." }
            request: { $ref: "#/components/schemas/JointFitRequest" }
            members:
              type: array
              items:
                type: object
                required: [condition]
                properties:
                  condition: { type: string }
                  recording_id: { type: string, format: uuid }
                  group_id: { type: string, format: uuid }

    ModelParameter:
      type: object
      required: [id, unit, description, initial, lower, upper, scaling, source, initial_for_subject, lower_for_subject, upper_for_subject]
      properties:
        id: { type: string }
        unit: { type: string }
        description: { type: string }
        initial: { type: number, description: "Default start before scaling." }
        lower: { type: number }
        upper: { type: number }
        scaling: { type: string, enum: [absolute, times_mgh, per_mgh], description: "How initial/lower/upper scale with m·g·h (N·m/rad)." }
        source: { type: string }
        initial_for_subject: { type: number, description: "In unit." }
        lower_for_subject: { type: number, description: "In unit." }
        upper_for_subject: { type: number, description: "In unit." }

    ModelList:
      type: object
      required: [models]
      properties:
        models:
          type: array
          items:
            type: object
            required: [name, description, citation, transfer_function, outputs, simulation, fixed, parameters, subject]
            properties:
              name: { type: string, description: "ic, ic-passive, ic-pid, ic-activation, ic-dual, impedance." }
              description: { type: string }
              citation: { type: string, description: "Where the family's transfer function comes from." }
              transfer_function: { type: string, description: "H written out, with its unit." }
              outputs:
                type: array
                description: "The measured FRFs the family predicts, in order (two for ic-dual: surface and visual; one otherwise)."
                items:
                  type: object
                  required: [id, description, stimulus_kind, unit]
                  properties:
                    id: { type: string, enum: [surface, visual, torque] }
                    description: { type: string }
                    stimulus_kind: { type: string, enum: [angle, torque], description: "What drives this FRF: an angle (rad) or a joint torque (N·m)." }
                    unit: { type: string, enum: ["1", "rad/(N·m)"], description: "Unit of H." }
              simulation: { type: boolean, description: "Whether POST /v1/simulations and swayid simulate run this family." }
              simulation_note: { type: string, description: "Why the simulator does not run it (present when simulation is false)." }
              fixed:
                type: array
                items:
                  type: object
                  required: [id, unit, description]
                  properties:
                    id: { type: string, enum: [m, h, J], description: "Empty list for impedance, which uses no subject quantity." }
                    unit: { type: string }
                    description: { type: string }
              parameters: { type: array, items: { $ref: "#/components/schemas/ModelParameter" } }
              subject:
                type: object
                properties:
                  m_kg: { type: number }
                  h_m: { type: number }
                  J_kgm2: { type: number }

    SimulationRequest:
      type: object
      additionalProperties: false
      required: [subject]
      properties:
        preset: { type: string, enum: [prts-80, prts-242], default: prts-80 }
        prts: { $ref: "#/components/schemas/PrtsSpec" }
        stimulus_design: { $ref: "#/components/schemas/StimulusDesign" }
        visual_design: { $ref: "#/components/schemas/StimulusDesign" }
        visual_amplitude_pp: { type: number, exclusiveMinimum: 0, maximum: 1000000, description: "Peak-to-peak visual-scene tilt, in unit (default amplitude_pp); with visual_design and model ic-dual." }
        cycles: { type: integer, minimum: 1, default: 6, description: "Complete periods; cycles × samples per period is at most 1000000 (refused with 422 before anything is simulated)." }
        sample_rate_hz: { type: number, minimum: 0.001, maximum: 1000000, default: 100, description: "In Hz (0.001 to 10⁶)." }
        amplitude_pp: { type: number, exclusiveMinimum: 0, maximum: 1000000, default: 1, description: "Peak-to-peak tilt, in unit (at most 10⁶ deg)." }
        unit: { $ref: "#/components/schemas/AngleUnit" }
        subject: { $ref: "#/components/schemas/Subject" }
        model: { type: string, default: ic }
        parameters: { type: object, additionalProperties: { type: number }, description: "By identifier, in the parameter's unit; unset ones take the model's default start." }
        noise_torque_rms_nm: { type: number, minimum: 0, maximum: 100000, default: 0, description: "RMS of pink noise on the ankle torque, in N·m (0–1e5)." }
        noise_sensor_rms: { type: number, minimum: 0, maximum: 1000000, default: 0, description: "RMS of pink noise on the sensed body angle, in unit (at most 10⁶ deg)." }
        seed: { type: integer, minimum: 0, default: 1 }
        skip_cycles: { type: integer, minimum: 0, default: 1 }
        label: { type: string, maxLength: 256 }
        condition: { type: string, maxLength: 256 }
        store: { type: boolean, default: false, description: "Also store the recording." }
