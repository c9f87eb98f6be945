//! Markdown tables: the header row, its `|---|` rule and the rows, all from one list of column
//! titles, so that every report table is written the same way and has the header's width.

/// A Markdown table with the column titles `header` and one line per row of `rows` (each row's
/// cells in header order), every line ending in a newline.
pub fn markdown_table<R, C, S>(header: &[&str], rows: R) -> String
where
    R: IntoIterator<Item = C>,
    C: IntoIterator<Item = S>,
    S: AsRef<str>,
{
    let mut s = String::new();
    push_line(&mut s, header);
    s.push('|');
    s.push_str(&"---|".repeat(header.len()));
    s.push('\n');
    for row in rows {
        let cells = push_line(&mut s, row);
        debug_assert_eq!(cells, header.len(), "a row of `{}`", header.join(", "));
    }
    s
}

/// Appends `| a | b |` and a newline to `s`; returns the number of cells.
fn push_line<C: IntoIterator<Item = S>, S: AsRef<str>>(s: &mut String, cells: C) -> usize {
    s.push('|');
    let mut n = 0;
    for cell in cells {
        s.push(' ');
        s.push_str(cell.as_ref());
        s.push_str(" |");
        n += 1;
    }
    s.push('\n');
    n
}

#[cfg(test)]
mod tests {
    use super::markdown_table;

    #[test]
    fn the_rule_and_every_row_have_the_header_s_width() {
        let t = markdown_table(&["k", "error"], [["1", "0.5"], ["2", "0.25"]]);
        assert_eq!(t, "| k | error |\n|---|---|\n| 1 | 0.5 |\n| 2 | 0.25 |\n");
        let empty = markdown_table(&["a"], std::iter::empty::<[String; 1]>());
        assert_eq!(empty, "| a |\n|---|\n");
    }
}
