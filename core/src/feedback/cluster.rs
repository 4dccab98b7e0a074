//! Utterances grouped into N clusters offline, by their words and by where they were said:
//! each distinct text is a TF-IDF vector (lower-cased words, a short stop list removed,
//! L2-normalised) joined to the histogram of the lap positions it was said at (24 bins,
//! L2-normalised, times `position_weight`), because a coach's synonyms share few words but the
//! same corners; then k-means (k-means++ seeding, the best of several seeded restarts by
//! inertia, each text weighted by how often it was said). The paper used a language model instead (`zcoach feedback prompt` prints its
//! prompt; its answer is applied with [`Clustering::from_mapping`]).
//!
//! Quality against the virtual coach's true categories: [`adjusted_rand_index`] and
//! [`purity`]. (k-means is written here: linfa's would bring a second version of `rand`.)

use std::collections::{BTreeMap, BTreeSet};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Words that carry no advice.
const STOP_WORDS: &[&str] = &[
    "a", "an", "the", "to", "on", "of", "you", "are", "is", "it", "so", "there", "here", "now",
    "that", "that's", "bit", "little", "next", "time", "your", "be", "with",
];

/// The words of a text, lower-cased, without stop words.
pub fn words(text: &str) -> Vec<String> {
    text.to_lowercase()
        .split(|c: char| !(c.is_alphanumeric() || c == '\''))
        .filter(|w| !w.is_empty() && !STOP_WORDS.contains(w))
        .map(str::to_string)
        .collect()
}

/// A clustering of texts.
#[derive(Debug, Clone, PartialEq)]
pub struct Clustering {
    /// Cluster of each distinct text.
    pub of_text: BTreeMap<String, usize>,
    /// A description per cluster (its most weighted words, or the language model's).
    pub descriptions: Vec<String>,
}

impl Clustering {
    /// A language model's answer: the cluster of each text and the description of each
    /// cluster. Cluster ids are renumbered 0..N in the order of their ids.
    pub fn from_mapping(
        of_text: &BTreeMap<String, String>,
        descriptions: &BTreeMap<String, String>,
    ) -> Result<Self, String> {
        if of_text.is_empty() {
            return Err("the mapping assigns no text to a cluster".into());
        }
        let ids: BTreeSet<&String> = of_text.values().chain(descriptions.keys()).collect();
        let number: BTreeMap<&String, usize> =
            ids.iter().enumerate().map(|(k, id)| (*id, k)).collect();
        Ok(Clustering {
            of_text: of_text
                .iter()
                .map(|(t, id)| (t.clone(), number[id]))
                .collect(),
            descriptions: ids
                .iter()
                .map(|id| {
                    descriptions
                        .get(*id)
                        .cloned()
                        .unwrap_or_else(|| format!("cluster {id}"))
                })
                .collect(),
        })
    }

    pub fn clusters(&self) -> usize {
        self.descriptions.len()
    }
}

/// Bins of the lap-position histogram.
pub const POSITION_BINS: usize = 24;

/// One utterance to cluster: its text and, if known, where on the lap it was said (fraction
/// of the lap in [0, 1)).
#[derive(Debug, Clone, PartialEq)]
pub struct Said {
    pub text: String,
    pub lap_fraction: Option<f64>,
}

/// TF-IDF (and positions) and k-means over what was said (with repeats: a text said often
/// weighs more) into `k` clusters (fewer if there are fewer distinct texts), seeded.
pub fn cluster_texts(
    said: &[Said],
    k: usize,
    position_weight: f64,
    seed: u64,
) -> Result<Clustering, String> {
    let mut count: BTreeMap<&str, usize> = BTreeMap::new();
    let mut places: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    for s in said {
        *count.entry(s.text.as_str()).or_default() += 1;
        let bins = places
            .entry(s.text.as_str())
            .or_insert_with(|| vec![0.0; POSITION_BINS]);
        if let Some(f) = s.lap_fraction {
            let b = ((f.rem_euclid(1.0) * POSITION_BINS as f64) as usize).min(POSITION_BINS - 1);
            bins[b] += 1.0;
        }
    }
    if count.is_empty() {
        return Err("no feedback to cluster".into());
    }
    if k == 0 {
        return Err("at least one cluster".into());
    }
    let distinct: Vec<&str> = count.keys().copied().collect();
    let weights: Vec<f64> = distinct.iter().map(|t| count[t] as f64).collect();
    let tokenised: Vec<Vec<String>> = distinct.iter().map(|t| words(t)).collect();
    let vocabulary: BTreeSet<&String> = tokenised.iter().flatten().collect();
    let index: BTreeMap<&String, usize> = vocabulary
        .iter()
        .enumerate()
        .map(|(i, w)| (*w, i))
        .collect();
    let n_docs = distinct.len() as f64;
    let mut df = vec![0.0; index.len()];
    for doc in &tokenised {
        for w in doc.iter().collect::<BTreeSet<_>>() {
            df[index[w]] += 1.0;
        }
    }
    let vectors: Vec<Vec<f64>> = tokenised
        .iter()
        .map(|doc| {
            let mut v = vec![0.0; index.len()];
            for w in doc {
                v[index[w]] += 1.0;
            }
            for (i, x) in v.iter_mut().enumerate() {
                // Smoothed IDF, as scikit-learn's default.
                *x *= ((1.0 + n_docs) / (1.0 + df[i])).ln() + 1.0;
            }
            normalise(&mut v);
            v
        })
        .collect();
    let vectors: Vec<Vec<f64>> = vectors
        .into_iter()
        .zip(&distinct)
        .map(|(mut v, t)| {
            let mut p = places[t].clone();
            normalise(&mut p);
            v.extend(p.into_iter().map(|x| x * position_weight));
            v
        })
        .collect();
    let k = k.min(distinct.len());
    let assignment = kmeans(&vectors, &weights, k, seed, 20);
    let words_list: Vec<&String> = vocabulary.iter().copied().collect();
    let descriptions = (0..k)
        .map(|c| {
            let mut score = vec![0.0; index.len()];
            for (d, v) in vectors.iter().enumerate() {
                if assignment[d] == c {
                    for (s, x) in score.iter_mut().zip(&v[..index.len()]) {
                        *s += x * weights[d];
                    }
                }
            }
            let mut top: Vec<usize> = (0..score.len()).filter(|&i| score[i] > 0.0).collect();
            top.sort_by(|&a, &b| score[b].total_cmp(&score[a]).then(a.cmp(&b)));
            top.iter()
                .take(3)
                .map(|&i| words_list[i].as_str())
                .collect::<Vec<_>>()
                .join(" / ")
        })
        .collect();
    Ok(Clustering {
        of_text: distinct
            .iter()
            .zip(&assignment)
            .map(|(t, c)| (t.to_string(), *c))
            .collect(),
        descriptions,
    })
}

fn normalise(v: &mut [f64]) {
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm > 0.0 {
        v.iter_mut().for_each(|x| *x /= norm);
    }
}

fn distance2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Weighted k-means: k-means++ seeding, Lloyd's iterations, the best of `restarts` seeded
/// runs by weighted inertia. Returns the cluster of each point; clusters are numbered by the
/// first point in each, so equal partitions give equal numbers.
pub fn kmeans(
    points: &[Vec<f64>],
    weights: &[f64],
    k: usize,
    seed: u64,
    restarts: usize,
) -> Vec<usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut best: Option<(f64, Vec<usize>)> = None;
    for _ in 0..restarts.max(1) {
        let (inertia, assignment) = kmeans_once(points, weights, k, &mut rng);
        if best.as_ref().is_none_or(|b| inertia < b.0 - 1e-12) {
            best = Some((inertia, assignment));
        }
    }
    let assignment = best.expect("at least one run").1;
    // Renumber by first appearance.
    let mut number: BTreeMap<usize, usize> = BTreeMap::new();
    assignment
        .iter()
        .map(|c| {
            let next = number.len();
            *number.entry(*c).or_insert(next)
        })
        .collect()
}

fn kmeans_once(
    points: &[Vec<f64>],
    weights: &[f64],
    k: usize,
    rng: &mut ChaCha8Rng,
) -> (f64, Vec<usize>) {
    let n = points.len();
    let mut centres: Vec<Vec<f64>> = vec![points[rng.random_range(0..n)].clone()];
    while centres.len() < k {
        let d: Vec<f64> = points
            .iter()
            .zip(weights)
            .map(|(p, w)| {
                w * centres
                    .iter()
                    .map(|c| distance2(p, c))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let total: f64 = d.iter().sum();
        let pick = if total > 0.0 {
            let mut u = rng.random_range(0.0..total);
            let mut chosen = n - 1;
            for (i, di) in d.iter().enumerate() {
                if u < *di {
                    chosen = i;
                    break;
                }
                u -= di;
            }
            chosen
        } else {
            rng.random_range(0..n)
        };
        centres.push(points[pick].clone());
    }
    let mut assignment = vec![0usize; n];
    for _ in 0..100 {
        let mut changed = false;
        for (i, p) in points.iter().enumerate() {
            let c = (0..k)
                .min_by(|&a, &b| distance2(p, &centres[a]).total_cmp(&distance2(p, &centres[b])))
                .expect("k >= 1");
            if c != assignment[i] {
                assignment[i] = c;
                changed = true;
            }
        }
        for (c, centre) in centres.iter_mut().enumerate() {
            let mut sum = vec![0.0; centre.len()];
            let mut w = 0.0;
            for (i, p) in points.iter().enumerate() {
                if assignment[i] == c {
                    for (s, x) in sum.iter_mut().zip(p) {
                        *s += weights[i] * x;
                    }
                    w += weights[i];
                }
            }
            if w > 0.0 {
                *centre = sum.into_iter().map(|s| s / w).collect();
            }
        }
        if !changed {
            break;
        }
    }
    let inertia = points
        .iter()
        .zip(&assignment)
        .zip(weights)
        .map(|((p, c), w)| w * distance2(p, &centres[*c]))
        .sum();
    (inertia, assignment)
}

/// The adjusted Rand index of two labelings of the same items (1: the same partition, about
/// 0: no better than chance).
pub fn adjusted_rand_index(a: &[usize], b: &[usize]) -> f64 {
    assert_eq!(a.len(), b.len(), "two labelings of the same items");
    let mut table: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    let mut rows: BTreeMap<usize, f64> = BTreeMap::new();
    let mut cols: BTreeMap<usize, f64> = BTreeMap::new();
    for (x, y) in a.iter().zip(b) {
        *table.entry((*x, *y)).or_default() += 1.0;
        *rows.entry(*x).or_default() += 1.0;
        *cols.entry(*y).or_default() += 1.0;
    }
    let pairs = |n: f64| n * (n - 1.0) / 2.0;
    let index: f64 = table.values().map(|&n| pairs(n)).sum();
    let sum_rows: f64 = rows.values().map(|&n| pairs(n)).sum();
    let sum_cols: f64 = cols.values().map(|&n| pairs(n)).sum();
    let total = pairs(a.len() as f64);
    if total == 0.0 {
        return 1.0;
    }
    let expected = sum_rows * sum_cols / total;
    let max = (sum_rows + sum_cols) / 2.0;
    if (max - expected).abs() < 1e-12 {
        return 1.0;
    }
    (index - expected) / (max - expected)
}

/// The share of items whose cluster's most common true label is their own.
pub fn purity(clusters: &[usize], truth: &[usize]) -> f64 {
    let mut table: BTreeMap<usize, BTreeMap<usize, usize>> = BTreeMap::new();
    for (c, t) in clusters.iter().zip(truth) {
        *table.entry(*c).or_default().entry(*t).or_default() += 1;
    }
    let hits: usize = table
        .values()
        .map(|m| m.values().copied().max().unwrap_or(0))
        .sum();
    hits as f64 / clusters.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::feedback::Category;
    use crate::feedback::phrases::phrases;

    #[test]
    fn indices_have_their_defining_values() {
        assert_eq!(adjusted_rand_index(&[0, 0, 1, 1], &[5, 5, 3, 3]), 1.0);
        assert!(adjusted_rand_index(&[0, 0, 1, 1], &[0, 1, 0, 1]) < 0.0);
        assert_eq!(purity(&[0, 0, 1, 1], &[1, 2, 3, 3]), 0.75);
        assert_eq!(
            words("Don't brake so soon!"),
            vec!["don't", "brake", "soon"]
        );
    }

    #[test]
    fn the_coachs_phrases_cluster_mostly_by_what_they_say() {
        // Words alone: every phrase once, nowhere in particular. Synonyms without a shared
        // word cannot be found this way, but phrases sharing the key words go together.
        let mut said = Vec::new();
        let mut truth = Vec::new();
        for c in Category::ALL {
            for p in phrases(c) {
                said.push(Said {
                    text: p.to_string(),
                    lap_fraction: None,
                });
                truth.push(c.code() as usize);
            }
        }
        let clustering = cluster_texts(&said, 7, 1.0, 1).unwrap();
        assert_eq!(clustering.clusters(), 7);
        let of = |t: &str| clustering.of_text[t];
        assert_eq!(of("brake earlier"), of("brake a bit earlier next time"));
        assert_eq!(of("too much steering"), of("less steering input"));
        let got: Vec<usize> = said.iter().map(|s| of(&s.text)).collect();
        let words_only = adjusted_rand_index(&got, &truth);
        assert!(words_only > 0.15, "ARI {words_only}");
        // Each category said in its own part of the lap, five times a phrase: positions
        // join the synonyms.
        let placed: Vec<Said> = said
            .iter()
            .zip(&truth)
            .flat_map(|(s, c)| {
                (0..5).map(move |k| Said {
                    text: s.text.clone(),
                    lap_fraction: Some((*c as f64 * 3.0 + k as f64 * 0.3) / 24.0),
                })
            })
            .collect();
        let c2 = cluster_texts(&placed, 7, 1.0, 1).unwrap();
        let got2: Vec<usize> = said.iter().map(|s| c2.of_text[&s.text]).collect();
        let with_places = adjusted_rand_index(&got2, &truth);
        assert!(
            with_places > words_only + 0.2,
            "{with_places} vs {words_only}"
        );
        assert!(purity(&got2, &truth) > 0.8);
        // Seeded: the same clustering again.
        assert_eq!(cluster_texts(&said, 7, 1.0, 1).unwrap(), clustering);
        assert!(
            cluster_texts(&[], 8, 1.0, 1)
                .unwrap_err()
                .contains("no feedback")
        );
    }

    #[test]
    fn a_language_models_mapping_is_renumbered_in_id_order() {
        let of_text = BTreeMap::from([
            ("brake earlier".to_string(), "3".to_string()),
            ("nice".to_string(), "1".to_string()),
        ]);
        let desc = BTreeMap::from([("1".to_string(), "Encouragement".to_string())]);
        let c = Clustering::from_mapping(&of_text, &desc).unwrap();
        assert_eq!(c.of_text["nice"], 0);
        assert_eq!(c.of_text["brake earlier"], 1);
        assert_eq!(c.descriptions, vec!["Encouragement", "cluster 3"]);
    }
}
