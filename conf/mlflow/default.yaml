# null: MLFLOW_TRACKING_URI if set, else sqlite:///<paths.output_dir>/mlflow.db
tracking_uri: null
