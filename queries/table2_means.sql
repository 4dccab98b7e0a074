-- Table II's means (zcoach study report's `table`: a.mean/a.n for self-practice, b.mean/b.n
-- for skill-sa): per participant, each metric's mean over the Evaluation trials (stage 5)
-- minus its mean over the Baseline trials (stage 1), a trial without a value (no completed
-- lap: no lap time) left out, a participant without a value in either stage left out; then
-- per stage-4 condition the mean of those changes and how many participants it has.
-- Consistency is per stage already (mean pairwise DTW of the stage's trajectories).
WITH per_stage AS (
  SELECT participant, stage4, stage,
         AVG(CASE WHEN success THEN 1.0 ELSE 0.0 END) AS success_rate,
         AVG(progress) AS lap_progress,
         AVG(lap_time) AS lap_time,
         AVG(expert_distance) AS expert_distance,
         AVG(jerk) AS jerk,
         AVG(CAST(lane_invasions AS DOUBLE)) AS lane_invasions
  FROM trials
  WHERE stage IN (1, 5)
  GROUP BY participant, stage4, stage
),
long AS (
  SELECT participant, stage4, stage, 'success rate' AS metric, success_rate AS v FROM per_stage
  UNION ALL SELECT participant, stage4, stage, 'lap progress', lap_progress FROM per_stage
  UNION ALL SELECT participant, stage4, stage, 'lap time', lap_time FROM per_stage
  UNION ALL SELECT participant, stage4, stage, 'expert distance', expert_distance FROM per_stage
  UNION ALL SELECT participant, stage4, stage, 'jerk', jerk FROM per_stage
  UNION ALL SELECT participant, stage4, stage, 'lane invasions', lane_invasions FROM per_stage
  UNION ALL SELECT participant, stage4, stage, 'consistency', consistency FROM stages
            WHERE stage IN (1, 5)
),
changes AS (
  SELECT e.participant, e.stage4, e.metric, e.v - b.v AS change
  FROM long e
  JOIN long b ON e.participant = b.participant AND e.metric = b.metric
  WHERE e.stage = 5 AND b.stage = 1 AND e.v IS NOT NULL AND b.v IS NOT NULL
)
SELECT metric, stage4 AS condition, COUNT(*) AS n, AVG(change) AS mean_change
FROM changes
GROUP BY metric, stage4
ORDER BY metric, condition;
