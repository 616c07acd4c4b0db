openapi: 3.1.0
info:
  title: rheolab
  version: 0.1.0
  description: >
    A virtual rheometer as a service. Specs and sweeps are queued in the database and run by
    workers; results are read back as JSON or CSV. SI units everywhere. Every POST needs
    `Content-Type: application/json` (else 415) and either the server's token (`--token` or
    RHEOLAB_TOKEN: `Authorization: Bearer <token>`, the scheme in any case; with a token
    configured it is required, else 401) or a same-origin request (an `Origin` other than the
    server, or `Sec-Fetch-Site: cross-site`, is 403). Bound to loopback, the server answers
    only to a `Host` naming it (else 403). A method a path does not have is 405, and every
    error is `application/problem+json`; a 500 names only an id the server's log explains.
servers:
  - url: /api/v1
paths:
  /health:
    get:
      summary: Database state (takes writes, locked, unreachable), queue depth, workers busy.
      responses:
        "200":
          description: healthy
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Health"}
        "503":
          description: the database is locked or unreachable
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Health"}
  /experiments:
    post:
      summary: Queue one spec (de-duplicated by its canonical hash and the code version).
      parameters:
        - {name: rerun, in: query, schema: {type: boolean}, description: run again even if cached}
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Spec"}
      responses:
        "201":
          description: queued
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Submitted"}
        "200":
          description: >-
            the same spec already ran (cached true) or is queued or running now (cached false):
            that run; concurrent submissions of one spec make one run
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Submitted"}
        "400": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Problem"}
        "403": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "415": {$ref: "#/components/responses/Problem"}
        "503": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
  /check:
    post:
      summary: >-
        The pre-flight verdict of a spec; runs nothing. Within a budget: a spec estimated over
        --max-preflight-particles is 422 (type /problems/preflight-budget, field lattice.dl), a
        pre-flight not ended within --preflight-timeout-s is 503 (type /problems/preflight-timeout).
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Spec"}
      responses:
        "200":
          description: verdict
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Verdict"}
        "400": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Problem"}
        "403": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "415": {$ref: "#/components/responses/Problem"}
        "503": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
  /sweeps:
    get:
      summary: The newest sweeps with their state, counts by state and progress, paginated.
      parameters:
        - {name: limit, in: query, schema: {type: integer, format: int64, default: 50, minimum: 1, maximum: 500}}
        - {name: offset, in: query, schema: {type: integer, format: int64, default: 0, minimum: 0}}
      responses:
        "200":
          description: page
          content:
            application/json:
              schema:
                type: object
                required: [sweeps, limit, offset]
                properties:
                  sweeps: {type: array, items: {$ref: "#/components/schemas/SweepSummary"}}
                  limit: {type: integer}
                  offset: {type: integer}
        "400": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
    post:
      summary: >-
        Expand a base spec and axes to queued runs. Every point is validated; points are
        pre-flighted in order up to about 2e6 particles in all, the rest by the workers when
        they claim them. A point whose spec already completed at this code version takes that
        run's report and results (cached_from) unless rerun=true.
      parameters:
        - {name: rerun, in: query, schema: {type: boolean}, description: run every point even if cached}
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/SweepRequest"}
      responses:
        "201":
          description: queued
          content:
            application/json:
              schema: {$ref: "#/components/schemas/SweepCreated"}
        "400": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Problem"}
        "403": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "415": {$ref: "#/components/responses/Problem"}
        "503": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
  /sweeps/{id}:
    get:
      summary: A sweep's state (completed once every run ended), counts by state, progress.
      parameters: [{$ref: "#/components/parameters/Id"}]
      responses:
        "200":
          description: sweep
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Sweep"}
        "404": {$ref: "#/components/responses/Problem"}
  /sweeps/{id}/cancel:
    post:
      summary: Cancel every queued or running run of a sweep (as /runs/{id}/cancel).
      parameters: [{$ref: "#/components/parameters/Id"}]
      responses:
        "200":
          description: requested
          content:
            application/json:
              schema:
                type: object
                required: [id, cancel_requested]
                properties:
                  id: {type: integer, format: int64}
                  cancel_requested: {type: integer, description: runs asked to stop}
        "404": {$ref: "#/components/responses/Problem"}
        "409": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Problem"}
        "403": {$ref: "#/components/responses/Problem"}
        "415": {$ref: "#/components/responses/Problem"}
        "503": {$ref: "#/components/responses/Problem"}
  /sweeps/{id}/moduli:
    get:
      summary: The sweep's rheometer table (JSON, or CSV with format=csv or Accept text/csv).
      parameters:
        - {$ref: "#/components/parameters/Id"}
        - {$ref: "#/components/parameters/Format"}
      responses:
        "200":
          description: table
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ModuliTable"}
            text/csv:
              schema: {type: string}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
  /sweeps/{id}/phase-map:
    get:
      summary: Points of a sweep on two axes, coloured by regime, status or a result field.
      parameters:
        - {$ref: "#/components/parameters/Id"}
        - {name: x, in: query, required: true, schema: {type: string}, description: "dotted spec path (fluid.eps_cs) or pi1, pi2, ga, mu"}
        - {name: y, in: query, required: true, schema: {type: string}}
        - {name: color, in: query, schema: {type: string, default: status}, description: "regime, status or a result field"}
      responses:
        "200":
          description: map
          content:
            application/json:
              schema: {$ref: "#/components/schemas/PhaseMap"}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
  /runs:
    get:
      summary: Runs, newest first, filtered and paginated.
      parameters:
        - {name: sweep, in: query, schema: {type: integer, format: int64}}
        - {name: scene, in: query, schema: {type: string}}
        - {name: state, in: query, schema: {type: string}}
        - {name: limit, in: query, schema: {type: integer, format: int64, default: 50, minimum: 1, maximum: 500}}
        - {name: offset, in: query, schema: {type: integer, format: int64, default: 0, minimum: 0}}
        - name: min.PATH
          in: query
          schema: {type: number}
          description: >-
            lower bound on a parameter: any numeric dotted spec path (min.fluid.viscosity.mu=1e-3)
            or a group (min.pi1, min.ga, min.pi2, min.mu); max.PATH likewise; at most 32
            parameter ranges (else 400)
      responses:
        "200":
          description: page
          content:
            application/json:
              schema: {$ref: "#/components/schemas/RunList"}
        "400": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
  /runs/{id}:
    get:
      summary: One run; its report once it ended.
      parameters: [{$ref: "#/components/parameters/Id"}]
      responses:
        "200":
          description: run
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Run"}
        "404": {$ref: "#/components/responses/Problem"}
  /runs/{id}/cancel:
    post:
      summary: Cancel a run (queued at once, running within a second); an ended run is 409.
      parameters: [{$ref: "#/components/parameters/Id"}]
      responses:
        "200":
          description: requested
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Cancelled"}
        "404": {$ref: "#/components/responses/Problem"}
        "409": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Problem"}
        "403": {$ref: "#/components/responses/Problem"}
        "415": {$ref: "#/components/responses/Problem"}
        "503": {$ref: "#/components/responses/Problem"}

  /runs/{id}/events:
    get:
      summary: Server-sent events, `progress` every half second and one `end`.
      parameters: [{$ref: "#/components/parameters/Id"}]
      responses:
        "200":
          description: event stream of {id, state, progress, eta_s}
          content:
            text/event-stream:
              schema: {type: string}
        "404": {$ref: "#/components/responses/Problem"}
  /runs/{id}/moduli:
    get:
      summary: The run's rheometer-table row (oscillatory shear).
      parameters:
        - {$ref: "#/components/parameters/Id"}
        - {$ref: "#/components/parameters/Format"}
      responses:
        "200":
          description: table
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ModuliTable"}
            text/csv:
              schema: {type: string}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
  /runs/{id}/profile:
    get:
      summary: A pipe run's velocity profile.
      parameters: [{$ref: "#/components/parameters/Id"}]
      responses:
        "200":
          description: profile
          content:
            application/json:
              schema:
                type: object
                required: [profile]
                properties:
                  profile:
                    type: array
                    items:
                      type: object
                      required: [r, u, u_std, n]
                      properties:
                        r: {type: number, description: radius (m)}
                        u: {type: [number, "null"], description: mean axial velocity (m/s)}
                        u_std: {type: [number, "null"], description: its standard deviation (m/s)}
                        n: {type: integer, description: particles in the bin}
        "404": {$ref: "#/components/responses/Problem"}
  /runs/{id}/energy:
    get:
      summary: A collapse run's energy series.
      parameters: [{$ref: "#/components/parameters/Id"}]
      responses:
        "200":
          description: energy
          content:
            application/json:
              schema:
                type: object
                required: [energy]
                properties:
                  energy:
                    type: array
                    items:
                      type: object
                      required: [t, kinetic, gravitational, internal, elastic, total]
                      properties:
                        t: {type: number, description: time (s)}
                        kinetic: {type: [number, "null"], description: J}
                        gravitational: {type: [number, "null"], description: J}
                        internal: {type: [number, "null"], description: J}
                        elastic: {type: [number, "null"], description: J}
                        total: {type: [number, "null"], description: J}
        "404": {$ref: "#/components/responses/Problem"}
  /runs/{id}/plots:
    get:
      summary: The names of a run's figures (by scene; none until it has a report).
      parameters: [{$ref: "#/components/parameters/Id"}]
      responses:
        "200":
          description: names
          content:
            application/json:
              schema:
                type: object
                required: [plots]
                properties:
                  plots: {type: array, items: {type: string}, description: "stress | profile | energy, front, snapshot-K"}
        "404": {$ref: "#/components/responses/Problem"}
  /runs/{id}/plots/{name}:
    get:
      summary: One figure of a run as SVG, its points carrying their data.
      parameters:
        - {$ref: "#/components/parameters/Id"}
        - {name: name, in: path, required: true, schema: {type: string}}
      responses:
        "200":
          description: figure
          content:
            image/svg+xml:
              schema: {type: string}
        "404": {$ref: "#/components/responses/Problem"}
  /sweeps/{id}/plots/{name}:
    get:
      summary: >-
        A sweep's figure as SVG: moduli (G', G'' against gamma0 or omega, log-log, linear limit and
        crossover marked), phase-map (x, y, color as for /phase-map), convergence (error against
        wall time). Points link to their runs.
      parameters:
        - {$ref: "#/components/parameters/Id"}
        - {name: name, in: path, required: true, schema: {type: string, enum: [moduli, phase-map, convergence]}}
        - {name: against, in: query, schema: {type: string, enum: [gamma0, omega]}}
        - {name: x, in: query, schema: {type: string}}
        - {name: y, in: query, schema: {type: string}}
        - {name: color, in: query, schema: {type: string}}
      responses:
        "200":
          description: figure
          content:
            image/svg+xml:
              schema: {type: string}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
components:
  parameters:
    Id: {name: id, in: path, required: true, schema: {type: integer, format: int64}}
    Format: {name: format, in: query, schema: {type: string, enum: [json, csv]}}
  responses:
    Problem:
      description: an error (RFC 9457)
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
  schemas:
    Problem:
      type: object
      required: [type, title, status, detail]
      properties:
        type: {type: string}
        title: {type: string}
        status: {type: integer}
        detail: {type: string}
        field: {type: string, description: dotted path of the wrong field}
        value: {type: string, description: the value given}
        allowed: {type: string, description: what is allowed}
        instance: {type: string, description: "an internal error's id in the server's log (/errors/ID)"}
        errors:
          type: array
          items: {type: object, required: [field, value, allowed]}
    Spec:
      type: object
      description: An experiment spec (docs/architecture.md "Contracts"); unknown fields are an error.
      required: [scene]
      properties:
        scene: {type: string, enum: [oscillatory_shear, pipe, collapse, channel]}
        fluid: {type: object}
        lattice: {type: object}
        geometry: {type: object}
        drive: {type: object}
        run: {type: object}
    SweepRequest:
      type: object
      required: [base, axes]
      properties:
        base: {$ref: "#/components/schemas/Spec"}
        axes:
          type: object
          description: "dotted path -> list of values, {log_from, log_to, points} or {from, to, points}"
    Submitted:
      type: object
      required: [id, state, spec_hash, cached]
      properties:
        id: {type: integer}
        state: {type: string}
        spec_hash: {type: string}
        cached: {type: boolean}
        preflighted: {type: boolean, description: "pre-flighted now (else, over the pre-flight budget, by its worker)"}
    SweepCreated:
      type: object
      required: [id, runs, cached, preflighted]
      properties:
        id: {type: integer}
        runs: {type: array, items: {type: integer}}
        cached: {type: integer, description: points answered from the store}
        preflighted: {type: integer, description: points pre-flighted at submission (the rest by the workers)}
    SweepSummary:
      type: object
      required: [id, state, runs, counts, progress, created_ms]
      properties:
        id: {type: integer}
        state: {type: string, enum: [queued, running, completed]}
        runs: {type: integer}
        counts: {type: object, additionalProperties: {type: integer}}
        progress: {type: number, description: fraction done (0 to 1)}
        created_ms: {type: integer}
    Sweep:
      type: object
      required: [id, state, runs, counts, progress, base, axes]
      properties:
        id: {type: integer}
        state: {type: string, enum: [queued, running, completed]}
        runs: {type: integer}
        counts: {type: object, additionalProperties: {type: integer}}
        progress: {type: number, description: fraction done (0 to 1)}
        base: {type: object}
        axes: {type: object}
        created_ms: {type: integer}
    Run:
      type: object
      required: [id, scene, spec_hash, state, progress, created_ms, version, spec]
      properties:
        id: {type: integer}
        sweep_id: {type: [integer, "null"]}
        scene: {type: string}
        spec_hash: {type: string}
        state: {type: string, enum: [queued, running, completed, unstable, failed, cancelled]}
        progress: {type: number, description: fraction done (0 to 1)}
        eta_s: {type: [number, "null"], description: estimated seconds to the end}
        created_ms: {type: integer}
        started_ms: {type: [integer, "null"]}
        finished_ms: {type: [integer, "null"]}
        wall_time_s: {type: [number, "null"]}
        version: {type: string}
        error: {type: [string, "null"]}
        cancel_requested: {type: boolean}
        attempts: {type: integer}
        cached_from: {type: [integer, "null"], description: the run whose report and results this one took}
        spec: {type: object, description: the normalised spec}
        report: {type: [object, "null"], description: the report (docs/architecture.md "Contracts")}
    RunList:
      type: object
      required: [runs, limit, offset]
      properties:
        runs: {type: array, items: {$ref: "#/components/schemas/Run"}}
        limit: {type: integer}
        offset: {type: integer}
    Cancelled:
      type: object
      required: [id, state, cancel_requested]
      properties:
        id: {type: integer}
        state: {type: string}
        cancel_requested: {type: boolean}
    Verdict:
      type: object
      required: [dt, limiting, limits, mach, cost, warnings]
      properties:
        dt: {type: number, description: time step (s)}
        limiting: {type: string}
        limits: {type: object, additionalProperties: {type: number}}
        mach: {type: number}
        gap_loading: {type: [number, "null"]}
        cost: {type: object, required: [particles, steps, particle_steps, estimated_seconds]}
        warnings: {type: array, items: {type: string}}
    Modulus:
      type: object
      required: [run_id, gamma0, omega, g_storage, g_loss, tan_delta, phase_angle_deg, g_complex_abs, eta_complex_abs, i3_i1, clean, corrected]
      properties:
        run_id: {type: integer}
        gamma0: {type: number, description: strain amplitude (-); the CSV shows it in %}
        omega: {type: number, description: angular frequency (rad/s)}
        g_storage: {type: [number, "null"], description: "G' (Pa)"}
        g_loss: {type: [number, "null"], description: "G'' (Pa)"}
        tan_delta: {type: [number, "null"]}
        phase_angle_deg: {type: [number, "null"], description: degrees}
        g_complex_abs: {type: [number, "null"], description: "|G*| (Pa)"}
        eta_complex_abs: {type: [number, "null"], description: "|eta*| (Pa s)"}
        i3_i1: {type: [number, "null"]}
        clean: {type: boolean}
        corrected: {type: boolean, description: moduli corrected for fluid inertia (else apparent)}
    ModuliTable:
      type: object
      required: [moduli]
      properties:
        moduli: {type: array, items: {$ref: "#/components/schemas/Modulus"}}
    PhaseMap:
      type: object
      required: [sweep_id, x, y, color, points]
      properties:
        sweep_id: {type: integer}
        x: {type: string}
        y: {type: string}
        color: {type: string}
        points:
          type: array
          items:
            type: object
            required: [run_id, x, y, color, state]
    Health:
      type: object
      required: [status, db, queue_depth, workers, workers_busy, version]
      properties:
        status: {type: string, enum: [ok, degraded]}
        db: {type: boolean, description: the database takes writes}
        database: {type: string, enum: [ok, locked, unreachable]}
        queue_depth: {type: integer}
        workers: {type: integer}
        workers_busy: {type: integer}
        threads_per_worker: {type: integer}
        version: {type: string}
