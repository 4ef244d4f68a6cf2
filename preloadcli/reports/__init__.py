"""Reports: the report models, their text, Markdown, JSON and table renderings, and the figures."""
