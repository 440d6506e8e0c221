-- One trigger function for both triggers of 0003 (which stays as databases
-- applied it): its two functions differed only in the sign of the change,
-- which TG_OP gives. The triggers are replaced in this migration's
-- transaction, so no statement runs between the old and the new.
CREATE FUNCTION locus_count_frames() RETURNS trigger LANGUAGE plpgsql AS $$
DECLARE
  sign bigint := CASE TG_OP WHEN 'INSERT' THEN 1 WHEN 'DELETE' THEN -1 END;
  n bigint;
  bytes bigint;
BEGIN
  IF sign IS NULL THEN
    RAISE EXCEPTION 'locus_count_frames: fired on %, not INSERT or DELETE', TG_OP;
  END IF;
  -- Once per statement, from its transition table; a statement that stored
  -- nothing (ON CONFLICT DO NOTHING) leaves the row alone, unlocked.
  SELECT count(*), coalesce(sum(record_bytes), 0) INTO n, bytes FROM changed_rows;
  IF n > 0 THEN
    UPDATE locus_frame_totals
      SET frames = frames + sign * n, record_bytes = record_bytes + sign * bytes;
  END IF;
  RETURN NULL;
END $$;

CREATE OR REPLACE TRIGGER locus_frames_count_inserts AFTER INSERT ON locus_frames
  REFERENCING NEW TABLE AS changed_rows FOR EACH STATEMENT
  EXECUTE FUNCTION locus_count_frames();
CREATE OR REPLACE TRIGGER locus_frames_count_deletes AFTER DELETE ON locus_frames
  REFERENCING OLD TABLE AS changed_rows FOR EACH STATEMENT
  EXECUTE FUNCTION locus_count_frames();

DROP FUNCTION locus_count_stored_frames();
DROP FUNCTION locus_count_deleted_frames();
