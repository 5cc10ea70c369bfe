name: table_to_json
description: Reads a CSV table and writes it back as CSV and as a JSON array of objects.
params:
  table: {default: data/objects.csv, doc: CSV file with a header row}
nodes:
  read: {type: csv_source, params: {path: "${table}"}}
  csv: {type: csv_sink, params: {path: objects.csv}}
  json: {type: json_sink, params: {path: objects.json}}
edges:
  - {from: read.record, to: csv.record}
  - {from: read.record, to: json.record}
