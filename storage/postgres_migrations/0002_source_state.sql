-- What the server knows of each source beyond its frames (storage/README.md,
-- "Source state"): the elevation-error controller, its history of steps, and
-- the scanner-to-body calibration.
CREATE TABLE locus_compensation (
  source_id text PRIMARY KEY,
  closed_loop boolean NOT NULL,
  k_p double precision NOT NULL,
  k_i double precision NOT NULL,
  integral_error_m double precision NOT NULL,
  delta_z_m double precision NOT NULL,
  steps numeric(20, 0) NOT NULL,
  last_step numeric(20, 0) NOT NULL
);

CREATE TABLE locus_compensation_history (
  source_id text NOT NULL,
  step numeric(20, 0) NOT NULL,
  error_m double precision NOT NULL,  -- NaN when no foot had a map
  delta_z_m double precision NOT NULL,
  closed_loop boolean NOT NULL,
  contacts bigint NOT NULL,
  PRIMARY KEY (source_id, step)
);

CREATE TABLE locus_calibration (
  source_id text PRIMARY KEY,
  -- sensor_in_body, the 3 x 4 matrix's 12 values row by row.
  sensor_in_body double precision[] NOT NULL,
  accuracy_m double precision NOT NULL,
  fitted_ns bigint NOT NULL
);
