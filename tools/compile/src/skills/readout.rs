//! What a trained model says about the expert laps, in evaluation mode: each lap's segments
//! (argmax boundaries) with p_{z,i} (the softmax of the latent logits) and the most likely skill,
//! the feedback cluster each skill's decoder favours, how much each skill works each channel,
//! the reconstruction error and the compression ratio, and the skills file built from them.
//!
//! Compression ratio (fixed definition): for each lap, its non-empty segments divided by the
//! runs of consecutive segments with the same most likely skill, averaged over laps. 1 means
//! every segment is a new skill; higher means the laps are told in fewer distinct skill runs.

use zcoach_core::protocol::{
    LapSegment, LapSegmentation, LatentSkill, SKILLS_FORMAT, SkillSegment, SkillsFile,
};
use zcoach_core::track::TrackId;

use super::dataset::Dataset;
use crate::denormals::flushed;
use crate::distributions::softmax;
use crate::model::{CompIle, Latent, Mode, Pass, Reconstruction};
use zcoach_core::feedback::cluster::kmeans;

/// A segment of a lap, in resampled steps `[start, end)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub start: usize,
    pub end: usize,
    pub latent: usize,
    pub p_z: Vec<f64>,
}

/// The evaluation pass, each lap's non-empty segments, and the latent vector that stands for
/// each skill (one-hot for concrete latents; the k-means centre for Gaussian ones).
pub struct Readout {
    pub pass: Pass<f32>,
    pub laps: Vec<Vec<Segment>>,
    pub skills: Vec<Vec<f32>>,
}

/// Reads the segments out; `skills` is K (for concrete latents, the latent dimension).
pub fn read_out(model: &CompIle<f32>, dataset: &Dataset, skills: usize, seed: u64) -> Readout {
    let pass = flushed(|| model.forward(&dataset.batch, Mode::Eval));
    let l = model.config.latent;
    // (lap, start, end, segment index) of every non-empty segment.
    let mut found = Vec::new();
    for (r, ends) in model.boundaries(&pass).iter().enumerate() {
        let mut start = 0;
        for (seg, &end) in ends.iter().enumerate() {
            if end > start {
                found.push((r, start, end, seg));
            }
            start = end;
        }
    }
    let (p, centres): (Vec<Vec<f64>>, Vec<Vec<f32>>) = match model.config.latent_dist {
        Latent::Concrete { .. } => (
            found
                .iter()
                .map(|&(r, _, _, seg)| {
                    let logits = &pass.segments[seg].logits_z[r * l..(r + 1) * l];
                    softmax(logits, l).iter().map(|v| *v as f64).collect()
                })
                .collect(),
            (0..l)
                .map(|k| (0..l).map(|j| if j == k { 1.0 } else { 0.0 }).collect())
                .collect(),
        ),
        Latent::Gaussian => {
            let means: Vec<Vec<f64>> = found
                .iter()
                .map(|&(r, _, _, seg)| {
                    pass.segments[seg].z[r * l..(r + 1) * l]
                        .iter()
                        .map(|v| *v as f64)
                        .collect()
                })
                .collect();
            gaussian_skills(&means, skills, seed)
        }
    };
    let mut laps: Vec<Vec<Segment>> = vec![Vec::new(); dataset.laps.len()];
    for (&(r, start, end, _), p_z) in found.iter().zip(p) {
        let latent = crate::model::forward::argmax(&p_z);
        laps[r].push(Segment {
            start,
            end,
            latent,
            p_z,
        });
    }
    Readout {
        pass,
        laps,
        skills: centres,
    }
}

/// Skills from Gaussian latents: the k-means clusters of the segments' latent means, and each
/// segment's p_{z,i} = softmax(-|mu_i - c_z|^2 / tau), tau the mean squared distance of the
/// segments to their own centre.
fn gaussian_skills(means: &[Vec<f64>], k: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<Vec<f32>>) {
    let k = k.min(means.len()).max(1);
    let assignment = kmeans(means, &vec![1.0; means.len()], k, seed, 10);
    let dim = means.first().map_or(0, Vec::len);
    let clusters = assignment.iter().copied().max().map_or(0, |m| m + 1);
    let mut centres = vec![vec![0.0; dim]; clusters];
    let mut count = vec![0.0; clusters];
    for (m, &c) in means.iter().zip(&assignment) {
        for (a, v) in centres[c].iter_mut().zip(m) {
            *a += v;
        }
        count[c] += 1.0;
    }
    for (c, n) in centres.iter_mut().zip(&count) {
        c.iter_mut().for_each(|v| *v /= n);
    }
    let d2 = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>();
    let tau = (means
        .iter()
        .zip(&assignment)
        .map(|(m, &c)| d2(m, &centres[c]))
        .sum::<f64>()
        / means.len().max(1) as f64)
        .max(1e-6);
    let p = means
        .iter()
        .map(|m| {
            let logits: Vec<f64> = centres.iter().map(|c| -d2(m, c) / tau).collect();
            softmax(&logits, clusters)
        })
        .collect();
    (
        p,
        centres
            .into_iter()
            .map(|c| c.into_iter().map(|v| v as f32).collect())
            .collect(),
    )
}

/// See the module's definition.
pub fn compression_ratio(laps: &[Vec<Segment>]) -> f64 {
    let ratios: Vec<f64> = laps
        .iter()
        .filter(|l| !l.is_empty())
        .map(|l| {
            let runs = 1 + l.windows(2).filter(|w| w[0].latent != w[1].latent).count();
            l.len() as f64 / runs as f64
        })
        .collect();
    ratios.iter().sum::<f64>() / ratios.len().max(1) as f64
}

/// Mean squared error of the actions (z-scored units) in evaluation mode.
pub fn reconstruction_mse(model: &CompIle<f32>, dataset: &Dataset, readout: &Readout) -> f64 {
    model.action_mse(&dataset.batch, &readout.pass)
}

/// For each skill, the feedback cluster the decoder's language logits favour for its latent
/// vector, and that cluster's probability (`None` without the language term).
pub fn latent_clusters(model: &CompIle<f32>, skills: &[Vec<f32>]) -> Vec<Option<(u32, f64)>> {
    let cfg = &model.config;
    let Some(language) = cfg.language else {
        return vec![None; skills.len()];
    };
    let rec = match cfg.reconstruction {
        Reconstruction::Tokens { classes } => classes,
        Reconstruction::Continuous {
            actions, states, ..
        } => actions + states,
    };
    skills
        .iter()
        .map(|z| {
            let mut h = model.decode1.forward(z, 1);
            crate::layers::relu(&mut h);
            let out = model.decode2.forward(&h, 1);
            let p = softmax(&out[rec..rec + language.clusters], language.clusters);
            let c = crate::model::forward::argmax(&p);
            Some((c as u32, p[c] as f64))
        })
        .collect()
}

/// How much the expert works each channel in a segment: each channel's standard deviation
/// over the segment's ticks, over the channel's deviation over all laps.
fn channel_activity(dataset: &Dataset, lap: usize, seg: &Segment) -> [f64; 3] {
    let l = &dataset.laps[lap];
    let kept = &dataset.kept[lap];
    let from = kept[seg.start];
    let to = kept.get(seg.end).copied().unwrap_or(l.len());
    let cols = [&l.steer, &l.throttle, &l.brake];
    let mut out = [0.0; 3];
    for (c, col) in cols.iter().enumerate() {
        let v = &col[from..to.max(from + 1)];
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let sd = (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64).sqrt();
        out[c] = sd / dataset.normalisation.std[super::dataset::STATE.len() + c];
    }
    out
}

/// Per latent skill, the channel shares (steer, throttle, brake) averaged over the segments
/// whose most likely skill it is; uniform for a skill no segment takes.
pub fn channel_shares(dataset: &Dataset, laps: &[Vec<Segment>], latents: usize) -> Vec<[f64; 3]> {
    let mut sum = vec![[0.0; 3]; latents];
    for (lap, segs) in laps.iter().enumerate() {
        for s in segs {
            let a = channel_activity(dataset, lap, s);
            for c in 0..3 {
                sum[s.latent][c] += a[c];
            }
        }
    }
    sum.into_iter()
        .map(|a| {
            let t: f64 = a.iter().sum();
            if t > 0.0 {
                [a[0] / t, a[1] / t, a[2] / t]
            } else {
                [1.0 / 3.0; 3]
            }
        })
        .collect()
}

/// The skills file: every lap's segmentation, the latent skills, and, for zpd, the fastest
/// lap's segments with their station ranges, the expert's points and the channel
/// probabilities `sum_z p_{z,i} share(channel | z)`.
pub fn skills_file(
    dataset: &Dataset,
    readout: &Readout,
    clusters: &[Option<(u32, f64)>],
    descriptions: Option<&[String]>,
    track: &TrackId,
) -> SkillsFile {
    let latents = clusters.len();
    let shares = channel_shares(dataset, &readout.laps, latents);
    // Each skill's feedback cluster description, and the name its segments carry.
    let cluster_descriptions: Vec<Option<String>> = clusters
        .iter()
        .map(|c| match (c, descriptions) {
            (Some((c, _)), Some(d)) => Some(d[*c as usize].clone()),
            _ => None,
        })
        .collect();
    let names: Vec<String> = cluster_descriptions
        .iter()
        .enumerate()
        .map(|(k, d)| match d {
            Some(d) => format!("z{k}: {d}"),
            None => format!("z{k}"),
        })
        .collect();
    let station = |lap: usize, step: usize| {
        let l = &dataset.laps[lap];
        let i = dataset.kept[lap].get(step).copied().unwrap_or(l.len() - 1);
        l.s[i]
    };
    let laps: Vec<LapSegmentation> = readout
        .laps
        .iter()
        .enumerate()
        .map(|(k, segs)| LapSegmentation {
            source: dataset.laps[k].source.clone(),
            trial: dataset.laps[k].trial,
            lap_time: dataset.laps[k].lap_time,
            segments: segs
                .iter()
                .map(|s| LapSegment {
                    start_index: s.start,
                    end_index: s.end,
                    start_s: station(k, s.start),
                    end_s: station(k, s.end),
                    latent: s.latent,
                    p_z: s.p_z.clone(),
                })
                .collect(),
        })
        .collect();
    let fastest = (0..dataset.laps.len())
        .min_by(|&a, &b| {
            dataset.laps[a]
                .lap_time
                .total_cmp(&dataset.laps[b].lap_time)
        })
        .expect("at least one lap");
    let lap = &dataset.laps[fastest];
    let segments = readout.laps[fastest]
        .iter()
        .map(|s| {
            let from = dataset.kept[fastest][s.start];
            let to = dataset.kept[fastest]
                .get(s.end)
                .copied()
                .unwrap_or(lap.len());
            let mut p = [0.0; 3];
            for (z, pz) in s.p_z.iter().enumerate() {
                for c in 0..3 {
                    p[c] += pz * shares[z][c];
                }
            }
            let total: f64 = p.iter().sum();
            let step = ((to - from) / 200).max(1);
            SkillSegment {
                start_s: lap.s[from],
                end_s: if to < lap.len() {
                    lap.s[to]
                } else {
                    track.length_m
                },
                p_steer: p[0] / total,
                p_throttle: p[1] / total,
                p_brake: 1.0 - p[0] / total - p[1] / total,
                expert: (from..to.max(from + 2).min(lap.len()))
                    .step_by(step)
                    .map(|i| [lap.x[i], lap.y[i]])
                    .collect(),
                skill: Some(names[s.latent].clone()),
            }
        })
        .collect();
    SkillsFile {
        format: SKILLS_FORMAT.into(),
        segments,
        track: Some(track.clone()),
        latents: (0..latents)
            .map(|k| LatentSkill {
                latent: k,
                name: names[k].clone(),
                cluster: clusters[k].map(|c| c.0),
                cluster_description: cluster_descriptions[k].clone(),
                cluster_p: clusters[k].map(|c| c.1),
                channel_p: shares[k],
            })
            .collect(),
        laps,
    }
}

/// Where a lap's driving changes, in resampled steps: where the expert starts or stops
/// braking, and where the track's curvature enters or leaves a corner (|curvature| crosses
/// `corner_curvature`).
pub fn feature_changes(dataset: &Dataset, lap: usize, corner_curvature: f64) -> Vec<usize> {
    let l = &dataset.laps[lap];
    let kept = &dataset.kept[lap];
    let step_of = |tick: usize| kept.partition_point(|&k| k < tick).min(kept.len() - 1);
    let mut out = Vec::new();
    for i in 1..l.len() {
        let braking = |j: usize| l.brake[j] > 0.02;
        let corner = |j: usize| l.curvature[j].abs() > corner_curvature;
        if braking(i) != braking(i - 1) || corner(i) != corner(i - 1) {
            out.push(step_of(i));
        }
    }
    out.dedup();
    out
}

/// How many of the segment boundaries (the starts of every segment but the first) fall within
/// `tolerance` steps of a change of braking or curvature, and the same share expected of
/// boundaries placed uniformly at random (the share of steps that near a change).
pub fn boundary_alignment(
    dataset: &Dataset,
    laps: &[Vec<Segment>],
    corner_curvature: f64,
    tolerance: usize,
) -> (f64, f64) {
    let (mut near, mut total, mut near_steps, mut steps) = (0usize, 0usize, 0usize, 0usize);
    for (k, segs) in laps.iter().enumerate() {
        let changes = feature_changes(dataset, k, corner_curvature);
        let close = |t: usize| changes.iter().any(|&c| c.abs_diff(t) <= tolerance);
        for s in segs.iter().skip(1) {
            total += 1;
            near += close(s.start) as usize;
        }
        for t in 1..dataset.kept[k].len() {
            steps += 1;
            near_steps += close(t) as usize;
        }
    }
    (
        near as f64 / total.max(1) as f64,
        near_steps as f64 / steps.max(1) as f64,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(start: usize, end: usize, latent: usize) -> Segment {
        Segment {
            start,
            end,
            latent,
            p_z: vec![],
        }
    }

    #[test]
    fn the_compression_ratio_counts_runs_of_the_same_skill() {
        // 4 segments in 2 runs, and 3 segments in 3 runs: (2 + 1) / 2.
        let laps = vec![
            vec![seg(0, 2, 1), seg(2, 4, 1), seg(4, 5, 3), seg(5, 9, 3)],
            vec![seg(0, 2, 1), seg(2, 4, 2), seg(4, 5, 1)],
        ];
        assert_eq!(compression_ratio(&laps), 1.5);
        assert_eq!(compression_ratio(&[]), 0.0);
    }

    #[test]
    fn gaussian_skills_are_clusters_of_latents_with_soft_membership() {
        let means = vec![
            vec![0.0, 0.0],
            vec![0.1, 0.0],
            vec![5.0, 5.0],
            vec![5.1, 5.0],
        ];
        let (p, centres) = gaussian_skills(&means, 2, 1);
        assert_eq!(centres.len(), 2);
        for row in &p {
            assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        }
        let argmax = |r: &Vec<f64>| crate::model::forward::argmax(r);
        assert_eq!(argmax(&p[0]), argmax(&p[1]));
        assert_ne!(argmax(&p[0]), argmax(&p[2]));
        assert!(p[0][argmax(&p[0])] > 0.99);
    }
}
