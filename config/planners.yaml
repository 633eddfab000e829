# Planner backends that talk to a service. The API key is never stored here: api_key_env names
# the environment variable that holds it. DELTA_BT_OPENAI_BASE_URL and DELTA_BT_OPENAI_MODEL
# override base_url and model.
openai:
  base_url: https://api.openai.com/v1   # any OpenAI-compatible chat-completions endpoint
  model: gpt-4o
  api_key_env: OPENAI_API_KEY
  timeout_s: 60
  temperature: 0.0
  vision: true                         # attach the scene images to the request
  record: null                         # a JSON Lines file to append every reply to (for replay)
