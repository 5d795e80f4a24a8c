<?xml version="1.0" encoding="utf-8"?>
<Policies>
	<Policy id="0" OptimizationMethod="sampling" SamplingType="regular" SamplingBase="zero" SamplingBaseDirection="preferred velocity" SamplingAngle="180" SpeedSamples="15" AngleSamples="19" SamplingRadius="maximum speed" RelaxationTime="0" IncludeBaseAsSample="true">
		<costfunction range="5" name="Karamouzas" />
	</Policy>
</Policies>
