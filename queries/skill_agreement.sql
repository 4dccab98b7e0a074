-- The skill-choice agreement (zcoach study report's `skill_agreement`): per way of choosing
-- the SkillSA skill, over the participants with a simulated student's truth, how many it
-- chose for (n), how often its choice was the learning model's best skill (best) and the
-- weakest channel (weakest). The live choice and each eq. 3 recomputed offline are counted
-- per stage-2 condition, the ablations over everyone; the constant choices and a coach who
-- knew the weakest channel over the participants whose model has a best skill.
WITH p AS (SELECT * FROM participants WHERE has_truth),
choices AS (
  SELECT chooser || ' (' || stage2 || ')' AS way, chosen AS c, best, weakest
    FROM p WHERE chosen IS NOT NULL
  UNION ALL SELECT 'eq. 3 by channel offline (' || stage2 || ')', channel, best, weakest
    FROM p WHERE channel IS NOT NULL
  UNION ALL SELECT 'eq. 3 by channel ablation', channel_ablation, best, weakest
    FROM p WHERE channel_ablation IS NOT NULL
  UNION ALL SELECT 'eq. 3 paper offline (' || stage2 || ')', zpd, best, weakest
    FROM p WHERE zpd IS NOT NULL
  UNION ALL SELECT 'eq. 3 paper ablation', zpd_ablation, best, weakest
    FROM p WHERE zpd_ablation IS NOT NULL
  UNION ALL SELECT 'always steer', 'steer', best, weakest FROM p WHERE best IS NOT NULL
  UNION ALL SELECT 'always throttle', 'throttle', best, weakest FROM p WHERE best IS NOT NULL
  UNION ALL SELECT 'always brake', 'brake', best, weakest FROM p WHERE best IS NOT NULL
  UNION ALL SELECT 'weakest channel', weakest AS c, best, weakest FROM p WHERE best IS NOT NULL
)
SELECT way AS chooser,
       COUNT(*) AS n,
       SUM(CASE WHEN c = best THEN 1 ELSE 0 END) AS best,
       SUM(CASE WHEN c = weakest THEN 1 ELSE 0 END) AS weakest
FROM choices
GROUP BY way
ORDER BY way;
