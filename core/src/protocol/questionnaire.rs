//! The post-study questionnaire as a form: its items (a question, a kind, the kind's bounds
//! or anchors) from a TOML file a lab can change, and each answer checked against its item.
//! The default form is the paper's "Racecar Driving Questionnaire" (14 items, all
//! mandatory), `config/questionnaires/racecar-driving.toml`, embedded here.

use serde::{Deserialize, Serialize};

/// The default form (the paper's appendix).
pub const DEFAULT_FORM: &str = include_str!("../../../config/questionnaires/racecar-driving.toml");

/// A questionnaire.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Form {
    pub title: String,
    #[serde(rename = "item")]
    pub items: Vec<Item>,
}

/// One question.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "RawItem")]
pub struct Item {
    /// The key of the answer (unique in the form).
    pub id: String,
    pub question: String,
    pub kind: Kind,
}

/// An item as the file writes it (every field named; serde cannot refuse unknown fields of
/// a flattened enum, so the kind is put together here).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawItem {
    id: String,
    question: String,
    kind: String,
    min: Option<f64>,
    max: Option<f64>,
    low: Option<String>,
    high: Option<String>,
}

impl TryFrom<RawItem> for Item {
    type Error = String;

    fn try_from(r: RawItem) -> Result<Self, String> {
        let id = r.id.clone();
        let need = |field: &str| format!("item {id:?}: a {} item needs `{field}`", r.kind);
        let kind = match r.kind.as_str() {
            "yes-no" => Kind::YesNo,
            "number" => Kind::Number {
                min: r.min.ok_or_else(|| need("min"))?,
                max: r.max.ok_or_else(|| need("max"))?,
            },
            "scale" => Kind::Scale {
                low: r.low.clone().ok_or_else(|| need("low"))?,
                high: r.high.clone().ok_or_else(|| need("high"))?,
            },
            "text" => Kind::Text,
            other => {
                return Err(format!(
                    "item {id:?}: kind {other:?} is not yes-no, number, scale or text"
                ));
            }
        };
        Ok(Self {
            id: r.id,
            question: r.question,
            kind,
        })
    }
}

/// What an answer is.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    YesNo,
    Number {
        min: f64,
        max: f64,
    },
    /// 1 to 5, with the words of both ends.
    Scale {
        low: String,
        high: String,
    },
    Text,
}

/// An answer, as stored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Answer {
    YesNo(bool),
    Number(f64),
    Text(String),
}

impl Form {
    /// Reads a form's text; the error names the item or line.
    pub fn parse(text: &str) -> Result<Self, String> {
        let form: Form = toml::from_str(text).map_err(|e| e.to_string())?;
        if form.items.is_empty() {
            return Err("a questionnaire needs at least one [[item]]".into());
        }
        let mut ids: Vec<&str> = form.items.iter().map(|i| i.id.as_str()).collect();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!("item id {:?} is there twice", w[0]));
        }
        for item in &form.items {
            if item.id.is_empty()
                || !item
                    .id
                    .bytes()
                    .all(|b| b.is_ascii_alphanumeric() || b == b'_')
            {
                return Err(format!("item id {:?}: letters, digits and _ only", item.id));
            }
            if let Kind::Number { min, max } = item.kind
                && !(min.is_finite() && max.is_finite() && min <= max)
            {
                return Err(format!("item {:?}: min must be at most max", item.id));
            }
        }
        Ok(form)
    }
}

impl Default for Form {
    fn default() -> Self {
        Self::parse(DEFAULT_FORM).expect("the shipped questionnaire parses")
    }
}

impl Item {
    /// Reads what a person typed as this item's answer, or says what is expected.
    pub fn read(&self, typed: &str) -> Result<Answer, String> {
        let t = typed.trim();
        match &self.kind {
            Kind::YesNo => match t.to_ascii_lowercase().as_str() {
                "y" | "yes" => Ok(Answer::YesNo(true)),
                "n" | "no" => Ok(Answer::YesNo(false)),
                _ => Err("answer yes or no".into()),
            },
            Kind::Number { min, max } => match t.parse::<f64>() {
                Ok(v) if v.is_finite() && (*min..=*max).contains(&v) => Ok(Answer::Number(v)),
                _ => Err(format!("a number from {min} to {max}")),
            },
            Kind::Scale { low, high } => match t.parse::<u8>() {
                Ok(v @ 1..=5) => Ok(Answer::Number(f64::from(v))),
                _ => Err(format!("1 ({low}) to 5 ({high})")),
            },
            Kind::Text if t.is_empty() => Err("an answer is needed (every item is)".into()),
            Kind::Text => Ok(Answer::Text(t.to_string())),
        }
    }

    /// Whether a stored answer fits this item (a file read back is checked, not trusted).
    pub fn accepts(&self, answer: &Answer) -> bool {
        match (&self.kind, answer) {
            (Kind::YesNo, Answer::YesNo(_)) => true,
            (Kind::Number { min, max }, Answer::Number(v)) => (*min..=*max).contains(v),
            (Kind::Scale { .. }, Answer::Number(v)) => v.fract() == 0.0 && (1.0..=5.0).contains(v),
            (Kind::Text, Answer::Text(t)) => !t.trim().is_empty(),
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_form_has_its_fourteen_items_with_their_anchors() {
        let f = Form::default();
        assert_eq!(f.items.len(), 14);
        let helpful = f
            .items
            .iter()
            .find(|i| i.id == "assistance_helpful")
            .unwrap();
        assert_eq!(
            helpful.kind,
            Kind::Scale {
                low: "Not helpful at all".into(),
                high: "Very helpful".into()
            }
        );
        let kinds = |k: fn(&Kind) -> bool| f.items.iter().filter(|i| k(&i.kind)).count();
        assert_eq!(kinds(|k| matches!(k, Kind::YesNo)), 3);
        assert_eq!(kinds(|k| matches!(k, Kind::Number { .. })), 2);
        assert_eq!(kinds(|k| matches!(k, Kind::Scale { .. })), 4);
        assert_eq!(kinds(|k| matches!(k, Kind::Text)), 5);
    }

    #[test]
    fn answers_are_read_as_typed_and_refused_with_what_is_expected() {
        let f = Form::default();
        let item = |id: &str| f.items.iter().find(|i| i.id == id).unwrap().clone();
        assert_eq!(item("licence").read(" Yes "), Ok(Answer::YesNo(true)));
        assert!(
            item("licence")
                .read("maybe")
                .unwrap_err()
                .contains("yes or no")
        );
        assert_eq!(item("gaming_hours").read("7.5"), Ok(Answer::Number(7.5)));
        assert!(
            item("gaming_hours")
                .read("200")
                .unwrap_err()
                .contains("0 to 168")
        );
        let scale = item("practice_challenge");
        assert_eq!(scale.read("4"), Ok(Answer::Number(4.0)));
        let err = scale.read("6").unwrap_err();
        assert!(err.contains("Did not challenge me at all"), "{err}");
        assert!(
            item("feedback").read("  ").is_err(),
            "every item is mandatory"
        );
        assert!(scale.accepts(&Answer::Number(3.0)) && !scale.accepts(&Answer::Number(3.5)));
        assert!(!scale.accepts(&Answer::Text("3".into())));
    }

    #[test]
    fn a_form_with_a_repeated_id_or_no_items_is_refused() {
        let twice = format!(
            "{DEFAULT_FORM}\n[[item]]\nid = \"licence\"\nquestion = \"again\"\nkind = \"text\"\n"
        );
        assert!(Form::parse(&twice).unwrap_err().contains("\"licence\""));
        assert!(Form::parse("title = \"x\"\nitem = []\n").is_err());
        let bad_kind = DEFAULT_FORM.replace("kind = \"yes-no\"", "kind = \"maybe\"");
        assert!(Form::parse(&bad_kind).unwrap_err().contains("\"maybe\""));
        let stray = DEFAULT_FORM.replace("kind = \"yes-no\"", "kind = \"yes-no\"\nweight = 2");
        assert!(Form::parse(&stray).unwrap_err().contains("weight"));
        let no_anchor = DEFAULT_FORM.replacen("low = \"Not helpful at all\"\n", "", 1);
        assert!(Form::parse(&no_anchor).unwrap_err().contains("`low`"));
    }
}
