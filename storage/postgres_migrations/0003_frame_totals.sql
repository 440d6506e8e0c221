-- Running totals of locus_frames, kept by triggers, so that retention's
-- checks in a Put read one row instead of counting the table
-- (storage/README.md, "PostgreSQL": Retention). Inserts and deletes keep
-- them; nothing updates record_bytes.
CREATE TABLE locus_frame_totals (
  one_row boolean PRIMARY KEY DEFAULT true CHECK (one_row),
  frames bigint NOT NULL,
  record_bytes bigint NOT NULL
);

-- No frame stored or deleted while the totals are first counted.
LOCK TABLE locus_frames IN SHARE MODE;
INSERT INTO locus_frame_totals (frames, record_bytes)
  SELECT count(*), coalesce(sum(record_bytes), 0) FROM locus_frames;

-- Once per statement, from its transition table; a statement that stored
-- nothing (ON CONFLICT DO NOTHING) leaves the row alone, unlocked.
CREATE FUNCTION locus_count_stored_frames() RETURNS trigger LANGUAGE plpgsql AS $$
DECLARE
  n bigint;
  bytes bigint;
BEGIN
  SELECT count(*), coalesce(sum(record_bytes), 0) INTO n, bytes FROM changed_rows;
  IF n > 0 THEN
    UPDATE locus_frame_totals SET frames = frames + n, record_bytes = record_bytes + bytes;
  END IF;
  RETURN NULL;
END $$;

CREATE FUNCTION locus_count_deleted_frames() RETURNS trigger LANGUAGE plpgsql AS $$
DECLARE
  n bigint;
  bytes bigint;
BEGIN
  SELECT count(*), coalesce(sum(record_bytes), 0) INTO n, bytes FROM changed_rows;
  IF n > 0 THEN
    UPDATE locus_frame_totals SET frames = frames - n, record_bytes = record_bytes - bytes;
  END IF;
  RETURN NULL;
END $$;

CREATE TRIGGER locus_frames_count_inserts AFTER INSERT ON locus_frames
  REFERENCING NEW TABLE AS changed_rows FOR EACH STATEMENT
  EXECUTE FUNCTION locus_count_stored_frames();
CREATE TRIGGER locus_frames_count_deletes AFTER DELETE ON locus_frames
  REFERENCING OLD TABLE AS changed_rows FOR EACH STATEMENT
  EXECUTE FUNCTION locus_count_deleted_frames();
