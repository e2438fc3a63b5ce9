//! The one CSV reader: RFC 4180 (quoted fields may hold commas, quotes and line breaks) by the
//! `csv` crate, a UTF-8 byte-order mark stripped, every header name unique, cells trimmed, rows
//! numbered by the file line they start on. Rows are read one at a time, so 10^6 rows cost one
//! record's memory beyond what the caller keeps.

/// Why a CSV text cannot be read as a table.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CsvError {
    #[error("the CSV has no header line")]
    Empty,
    #[error("the header names column `{0}` twice; name each column once")]
    DuplicateColumn(String),
    #[error("column `{0}` is not in the CSV header (columns: {1})")]
    MissingColumn(String, String),
    #[error("line {line}: {message}")]
    Malformed { line: u64, message: String },
}

/// A CSV text's header, and its rows to read.
pub struct Csv<'a> {
    pub header: Vec<String>,
    reader: ::csv::Reader<&'a [u8]>,
    text: &'a str,
}

impl<'a> Csv<'a> {
    /// Reads the header of `text` (a BOM before it is not part of the first name).
    pub fn new(text: &'a str) -> Result<Self, CsvError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut reader = ::csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .trim(::csv::Trim::All)
            .from_reader(text.as_bytes());
        let header: Vec<String> = reader.headers().map_err(malformed)?.iter().map(str::to_string).collect();
        if header.is_empty() || header.iter().all(String::is_empty) {
            return Err(CsvError::Empty);
        }
        for (i, name) in header.iter().enumerate() {
            if header[..i].contains(name) {
                return Err(CsvError::DuplicateColumn(name.clone()));
            }
        }
        Ok(Self { header, reader, text })
    }

    /// The position of column `name`, or an error listing the columns there are.
    pub fn column(&self, name: &str) -> Result<usize, CsvError> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| CsvError::MissingColumn(name.into(), self.header.join(", ")))
    }

    /// Calls `f(line, row)` for each row in order (`line`: the file line it starts on, from 1).
    pub fn rows<E: From<CsvError>>(
        &mut self,
        mut f: impl FnMut(u64, &::csv::StringRecord) -> Result<(), E>,
    ) -> Result<(), E> {
        let mut record = ::csv::StringRecord::new();
        // The file's own line numbers, blank lines included (the crate's skip them), counted
        // from the byte offset where each record starts.
        let (mut at, mut line) = (0usize, 1u64);
        while self.reader.read_record(&mut record).map_err(malformed)? {
            let mut start = record.position().map_or(at, |p| p.byte() as usize).min(self.text.len());
            // The position is where reading began, before any blank lines the record follows.
            while matches!(self.text.as_bytes().get(start), Some(b'\n' | b'\r')) {
                start += 1;
            }
            line += self.text.as_bytes()[at.min(start)..start].iter().filter(|&&b| b == b'\n').count() as u64;
            at = start;
            f(line, &record)?;
        }
        Ok(())
    }
}

/// For callers whose errors are sentences.
impl From<CsvError> for String {
    fn from(e: CsvError) -> Self {
        e.to_string()
    }
}

fn malformed(e: ::csv::Error) -> CsvError {
    let line = e.position().map_or(0, |p| p.line());
    CsvError::Malformed { line, message: e.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A header and its rows (line, cells).
    type Table = (Vec<String>, Vec<(u64, Vec<String>)>);

    fn table(text: &str) -> Result<Table, CsvError> {
        let mut csv = Csv::new(text)?;
        let mut rows = Vec::new();
        csv.rows::<CsvError>(|line, r| {
            rows.push((line, r.iter().map(str::to_string).collect()));
            Ok(())
        })?;
        Ok((csv.header, rows))
    }

    #[test]
    fn quoted_fields_keep_their_commas_and_quotes_and_lines_are_the_file_s() {
        let (header, rows) = table("\u{feff}g,v\n\"sac, 2\",\"-1,5\"\n\n\"say \"\"hi\"\"\",3\n").unwrap();
        assert_eq!(header, ["g", "v"], "the BOM is not part of the first name");
        assert_eq!(rows[0], (2, vec!["sac, 2".into(), "-1,5".into()]));
        assert_eq!(rows[1], (4, vec!["say \"hi\"".into(), "3".into()]), "blank lines skipped, counted");
    }

    #[test]
    fn a_duplicated_or_missing_column_is_refused() {
        assert_eq!(Csv::new("a,b,a\n1,2,3\n").err(), Some(CsvError::DuplicateColumn("a".into())));
        assert_eq!(Csv::new("").err(), Some(CsvError::Empty));
        let csv = Csv::new("a,b\n").unwrap();
        assert_eq!(csv.column("c").unwrap_err(), CsvError::MissingColumn("c".into(), "a, b".into()));
    }
}
